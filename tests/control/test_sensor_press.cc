// SPDX-License-Identifier: Apache-2.0
// The sensor as an instrument in the cell (issue #12.4): a static press of the peg on the hole's bottom, a known
// (true) contact force, reads within the drawn calibration error, and the converter's counts show in the readings.
#include <catch2/catch.hpp>

#include <cmath>

#include "daemon/control/arm_monitor.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

struct Press {
  double read_fz = 0, true_fz = 0;  // N, means over the last second
  double worst_fraction = 0;        // of a converter count, over the differences of the readings' fz
  double gain_fz = 1;
  double lsb = 0;
};

Press press(sim::PerturbLevel level, std::uint64_t seed) {
  RobotSettings settings;
  settings.timing = ideal_timing();  // the clocks are not what this tests
  settings.cell.seed = seed;
  settings.cell.perturb = level;
  World world(settings);
  test::hold(world, 0.25);
  world.cell.sensor().tare(6);  // in free air: removes the payload's mass error, as the strategy's zero-sensor does
  Press out;
  out.gain_fz = world.cell.drawn().perturbation.calibration(2, 2);
  out.lsb = world.cell.sensor().count_size()[2];
  int n = 0;
  double first = NAN;
  // The paper's command over the true hole: the round peg goes in and rests on the bottom, pressing at -10 N read.
  test::run_motion(world, std::make_unique<MComplyMotion>(test::paper_command(0, 8.0), Pose::Identity()), [&] {
    if (world.cell.time() < 7.0) return;  // 55 mm at 10 mm/s, then settled
    const sim::SensorSample* s = world.cell.sensor().latest_taken();
    if (!s) return;
    const double fz = s->wrench_S[2];
    if (std::isnan(first)) first = fz;
    if (out.lsb > 0) {
      const double counts = (fz - first) / out.lsb;
      out.worst_fraction = std::max(out.worst_fraction, std::abs(counts - std::round(counts)));
    }
    out.read_fz += fz;
    out.true_fz += world.cell.contact().wrench_T[2];
    ++n;
  });
  out.read_fz /= n;
  out.true_fz /= n;
  REQUIRE(world.cell.contact().bottom);
  return out;
}

}  // namespace

TEST_CASE("a static press on the bottom reads the true force within the sensor's calibration error", "[sim][instrument]") {
  SECTION("nominal perturbation: gain and cross-talk drawn, 12-bit counts") {
    const Press p = press(sim::PerturbLevel::nominal, 3);
    INFO("read " << p.read_fz << " N, true " << p.true_fz << " N, fz gain " << p.gain_fz);
    REQUIRE(p.true_fz < -5);
    // Within the calibration error: 2 % gain and 1 % of full scale cross-talk from the (small) other axes.
    CHECK(std::abs(p.read_fz - p.true_fz) <= 0.02 * std::abs(p.true_fz) + 0.1);
    // The drawn gain is what shows (the press is along z; the other axes carry little).
    CHECK(p.read_fz / p.true_fz == Approx(p.gain_fz).margin(0.006));
    // The converter's counts: the readings differ by whole counts of 58.6 mN.
    CHECK(p.lsb == Approx(240.0 / 4096));
    CHECK(p.worst_fraction < 0.01);
  }
  SECTION("no perturbation: an ideal instrument, reading the true force to the noise") {
    const Press p = press(sim::PerturbLevel::none, 3);
    CHECK(p.gain_fz == 1);
    CHECK(p.lsb == 0);
    CHECK(std::abs(p.read_fz - p.true_fz) < 0.05);
  }
}
