// SPDX-License-Identifier: Apache-2.0
// The cell's free-running clocks (issue #13.4; docs/cell.md "Clocks"): under the paper's timing the age of the
// sample the monitor uses is a random variable that fills its range; the ideal timing stays synchronous; the
// controller's clock runs at its own drawn rate; all of it seeded.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <vector>

#include "daemon/control/arm_monitor.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

struct Cycles {
  std::vector<double> ages;   // s, the monitor's sample age at each cycle
  std::vector<double> times;  // s, each cycle's time
  std::vector<double> fz;     // N, the sample's fz the monitor used
  double controller_rate = 0, sensor_rate = 0;
};

// Holds the arm in free air under MCOMPLY with no bias for `seconds`, recording every cycle.
Cycles run_free(const TimingSettings& timing, std::uint64_t seed, double seconds, bool drawn_world = false) {
  RobotSettings settings;
  settings.timing = timing;
  settings.cell.seed = seed;
  settings.cell.start_height = 0.060;
  if (drawn_world) {
    settings.cell.start = sim::StartPose::home;
    settings.cell.block = sim::BlockPlacement::drawn;
    settings.cell.perturb = sim::PerturbLevel::nominal;
    settings.cell.vision.model = sim::VisionErrorModel::gaussian;
  }
  World world(settings);
  MComplyParameters p = test::paper_command(0, seconds);
  p.bias.setZero();
  Cycles c;
  std::int64_t last = -1;
  test::run_motion(world, std::make_unique<MComplyMotion>(p, Pose::Identity()), [&] {
    const CycleReport& r = world.controller.report();
    if (r.cycle != last && r.sample_age >= 0) {
      c.ages.push_back(r.sample_age);
      c.times.push_back(r.time);
      c.fz.push_back(r.sample_C[2]);
    }
    last = r.cycle;
  });
  c.controller_rate = world.controller.clock_rate_error();
  c.sensor_rate = world.cell.drawn().sensor_rate_error;
  return c;
}

}  // namespace

TEST_CASE("paper timing: over 10 s the sample age takes 20+ values and fills every 1 ms bin of its range",
          "[sim][clocks]") {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Cycles c = run_free(paper_timing(), seed, 10.0);
    REQUIRE(c.ages.size() > 300);
    std::set<long> distinct, bins;
    double lo = 1, hi = 0;
    for (double a : c.ages) {
      distinct.insert(std::lround(a * 1e9));  // to the nanosecond
      bins.insert(static_cast<long>(std::floor(a * 1e3 + 1e-9)));
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    INFO("seed " << seed << ": " << distinct.size() << " distinct ages in [" << lo * 1e3 << ", " << hi * 1e3
                 << "] ms, " << bins.size() << " bins");
    CHECK(distinct.size() >= 20);
    const long first = static_cast<long>(std::floor(lo * 1e3 + 1e-9)), last = static_cast<long>(std::floor(hi * 1e3 + 1e-9));
    for (long b = first; b <= last; ++b) CHECK(bins.count(b) == 1);
    // The range is the transport delay plus up to one sensor period.
    CHECK(lo >= 0.002 - 1e-9);
    CHECK(hi < 0.002 + 0.016 + 0.002);
    CHECK(hi - lo > 0.014);
    // The clocks' drawn rates are within their documented bounds.
    CHECK(std::abs(c.controller_rate) <= 50e-6);
    CHECK(std::abs(c.sensor_rate) <= 100e-6);
    CHECK(c.controller_rate != 0);
  }
  // Same seed, same ages (determinism); another seed, other ages.
  const Cycles a = run_free(paper_timing(), 7, 2.0), b = run_free(paper_timing(), 7, 2.0), d = run_free(paper_timing(), 8, 2.0);
  CHECK(a.ages == b.ages);
  CHECK(a.ages != d.ages);
  // And in a drawn, perturbed world (home start, drawn block, nominal perturbation, Gaussian vision): the same seed
  // gives the same samples, to the bit.
  const Cycles p = run_free(paper_timing(), 9, 1.0, true), q = run_free(paper_timing(), 9, 1.0, true);
  REQUIRE(p.fz.size() > 30);
  CHECK(p.fz == q.fz);
  CHECK(p.ages == q.ages);
}

TEST_CASE("paper timing: the controller's cycles come at its own drifting, jittered rate", "[sim][clocks]") {
  const Cycles c = run_free(paper_timing(), 4, 10.0);
  REQUIRE(c.times.size() > 300);
  std::set<long> intervals;
  for (std::size_t i = 1; i < c.times.size(); ++i) intervals.insert(std::lround((c.times[i] - c.times[i - 1]) * 1e3));
  // Cycles fall on physics steps; the jitter makes some 27 or 29 ms apart, never far from 28.
  CHECK(intervals.count(28) == 1);
  CHECK(*intervals.begin() >= 27);
  CHECK(*intervals.rbegin() <= 29);
  const double mean = (c.times.back() - c.times.front()) / static_cast<double>(c.times.size() - 1);
  CHECK(mean == Approx(0.028 * (1 + c.controller_rate)).margin(0.002 / static_cast<double>(c.times.size())));
}

TEST_CASE("ideal timing: synchronous clocks, every sample 0 ms old", "[sim][clocks]") {
  const Cycles c = run_free(ideal_timing(), 1, 1.0);
  REQUIRE(c.ages.size() > 900);
  for (double a : c.ages) CHECK(a == 0);
  CHECK(c.controller_rate == 0);
  CHECK(c.sensor_rate == 0);
}
