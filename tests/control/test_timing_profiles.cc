// SPDX-License-Identifier: Apache-2.0
// The timing profiles and free settings (issue #14): the modern profile's 1 ms cycles, the ALTER port's step guard
// scaling with the period as a speed, MCOMPLY's gain meaning the same under every period, and a clear sentence for
// settings the clocks cannot run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/timing_options.h"
#include "daemon/control/units.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

RobotSettings free_space(const TimingSettings& timing) {
  RobotSettings s;
  s.timing = timing;
  s.cell.start_height = 0.060;
  return s;
}

// A pure bias along the tool's z in free air: the port sees bias * period each cycle.
Completion free_air_push(const TimingSettings& timing, double speed, double seconds) {
  World world(free_space(timing));
  MComplyParameters p;
  p.bias << 0, 0, speed, 0, 0, 0;
  p.timeout = seconds;
  return test::run_motion(world, std::make_unique<MComplyMotion>(p, Pose::Identity()));
}

}  // namespace

TEST_CASE("timing: the modern profile polls the ALTER port at every 1 ms physics step", "[quick][timing]") {
  World world(free_space(modern_timing()));
  CHECK(world.controller.period() == Approx(0.001));
  CHECK(world.cell.sensor().settings().period == Approx(0.001));
  CHECK(world.cell.sensor().settings().transport_delay == Approx(0.001));
  const std::int64_t first = world.controller.cycle_index();
  int cycles = 0;
  for (int k = 0; k < 50; ++k) {
    cycles += world.controller.before_physics_step(false) ? 1 : 0;
    world.cell.step();
  }
  CHECK(cycles == 50);
  CHECK(world.controller.cycle_index() - first == 50);
  // and the sensor delivers a sample every step, readable 1 ms after it was taken
  const sim::SensorSample* s = world.cell.sensor().latest_available(world.cell.time());
  REQUIRE(s);
  CHECK(world.cell.time() - s->measured_at <= 0.002 + 1e-9);
}

TEST_CASE("timing: the ALTER step guard is a speed, scaled to the period", "[quick][timing]") {
  World paper(free_space(paper_timing()));
  World modern(free_space(modern_timing()));
  CHECK(paper.controller.alter_step_limit()[0] == 0.002);  // bit for bit the paper's guard
  CHECK(paper.controller.alter_step_limit()[3] == 0.02);
  CHECK(modern.controller.alter_step_limit()[2] == Approx(0.002 / 28));
  CHECK(modern.controller.alter_step_limit()[5] == Approx(0.02 / 28));
  TimingSettings eight = with_overrides(paper_timing(), TimingOverrides{0.008, {}, {}});
  World w8(free_space(eight));
  CHECK(w8.controller.alter_step_limit()[1] == Approx(0.002 * 8 / 28));
}

TEST_CASE("timing: the same speed passes or trips the guard under every period", "[sim][timing]") {
  // 71 mm/s is the guard: 60 mm/s runs to its timeout, 80 mm/s is refused at its first cycle, at 28, 8 and 1 ms.
  for (const TimingSettings& t : {paper_timing(), with_overrides(paper_timing(), TimingOverrides{0.008, {}, {}}),
                                  modern_timing()}) {
    INFO(t.name);
    const Completion slow = free_air_push(t, 0.060, 0.2);
    CHECK(slow.outcome == Outcome::timeout);
    CHECK(slow.moved_C[2] == Approx(0.060 * slow.cycles * t.alter_period).margin(1e-9));
    const Completion fast = free_air_push(t, 0.080, 0.2);
    CHECK(fast.outcome == Outcome::protective_stop);
    CHECK(fast.cause == ProtectiveCause::offset_limit);
    CHECK(fast.axis == 2);
  }
}

namespace {

// The paper's command (gain 1 (mm/s)/N, bias 10 mm/s) with gain and bias scaled by the same factor, so that the
// press still balances at 10 N, down to the loop bound gain * K * delay <= 0.5 (design 4a; the strategy's own
// check). On the servo arm the delay is the servo's ramp lag 2 zeta / w_n (12.7 ms) plus the sensor's transport
// delay and a cycle: at the tip's 174 N/mm the paper's gain gives 2.7, and the loop is at its phase limit (at
// crossover the servo's two poles and the 3 ms of clocks take 180 degrees); measured, it chatters by 11 N. The
// rigid arm of before had 3 ms of delay (0.5 at the paper's gain), so the paper's command was the bound itself.
MComplyParameters press_within_loop_bound(const World& world, double threshold_N, double timeout, double* scale) {
  const auto& arm = world.cell.arm().settings();
  const double delay = 2 * arm.servo_damping_ratio / arm.servo_natural_frequency +
                       world.cell.sensor().settings().transport_delay + world.controller.period();
  const double stiffness = world.cell.nominal_tip_stiffness_T()[2];  // N/m along the press
  MComplyParameters p = test::paper_command(threshold_N, timeout);
  *scale = std::min(1.0, 0.5 / (p.accommodation(2, 2) * stiffness * delay));
  p.accommodation *= *scale;
  p.bias *= *scale;
  return p;
}

}  // namespace

TEST_CASE("timing: an MCOMPLY press under modern stops at its threshold, without chatter", "[sim][timing][mcomply]") {
  // The paper's command within the loop bound (above) onto the block's top face, 2 mm above it: with a 1 ms loop
  // the press is a first-order approach to -10 N, so a 5 N threshold stops it on the way in.
  RobotSettings settings;
  settings.timing = modern_timing();
  World world(settings);
  double scale = 1;
  const MComplyParameters command = press_within_loop_bound(world, 5, 10, &scale);
  // The impact: the arm's effective mass at the tip (the motors' reflected inertia, ~10 kg) arriving at the bias
  // speed through the tip's stiffness, v sqrt(K m). At the paper's 10 mm/s that is 13.4 N (measured 13.4 N):
  // over the threshold at the touch. Scaled, it stays under it, and the loop's own approach sets the stop.
  INFO("gain and bias scaled by " << scale << " to the loop bound");
  CHECK(scale < 1);
  const Pose target = Pose(Eigen::Translation3d(0.035, 0, 0.002 - world.cell.settings().start_height)) *
                      world.controller.X_WT_command();
  test::run_motion(world, std::make_unique<StraightMove>(target, Vector6::Zero(), Pose::Identity()));
  test::hold(world, 0.25);
  world.cell.sensor().tare(6);
  double peak = 0;
  int crossings = 0;  // the z force crossing -2.5 N upwards again once pressed: a bounce
  bool pressed = false;
  const Completion done =
      test::run_motion(world, std::make_unique<MComplyMotion>(command, Pose::Identity()), [&] {
        const double fz = world.controller.report().sample_C[2];
        peak = std::max(peak, -fz);
        if (fz < -2.5) pressed = true;
        if (pressed && fz > -1.0) {
          ++crossings;
          pressed = false;
        }
      });
  REQUIRE(done.outcome == Outcome::force);
  CHECK(done.axis == 2);
  CHECK(-done.wrench_C[2] > 5);
  CHECK(-done.wrench_C[2] < 7.5);  // stops within a couple of 1 ms cycles of the crossing
  CHECK(peak < 7.5);
  // At most one rebound at the impact, none after it.
  CHECK(crossings <= 1);
  // With no threshold the same press settles where the bias balances the gain, 10 N, and stays there: over its
  // last second the monitor's samples keep within the sensor's noise of it (docs/timing.md).
  World settle(settings);
  test::run_motion(settle, std::make_unique<StraightMove>(target, Vector6::Zero(), Pose::Identity()));
  test::hold(settle, 0.25);
  settle.cell.sensor().tare(6);
  const double t0 = settle.cell.time();
  std::vector<double> samples;
  samples.reserve(1100);
  const Completion held = test::run_motion(
      settle, std::make_unique<MComplyMotion>(press_within_loop_bound(settle, 0, 3.0, &scale), Pose::Identity()), [&] {
        if (settle.cell.time() - t0 < 2.0) return;  // the 2 mm approach takes ~1.1 s
        samples.push_back(settle.controller.report().sample_C[2]);
      });
  CHECK(held.outcome == Outcome::timeout);
  REQUIRE(samples.size() > 900);
  // Noise is 0.1 N per sample (the sensor's); chatter would show in 20 ms means, which average the noise out.
  double sum = 0, low = 1e9, high = -1e9, mean_low = 1e9, mean_high = -1e9;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    sum += samples[i];
    low = std::min(low, samples[i]);
    high = std::max(high, samples[i]);
    if (i + 20 <= samples.size()) {
      double window = 0;
      for (std::size_t j = i; j < i + 20; ++j) window += samples[j];
      mean_low = std::min(mean_low, window / 20);
      mean_high = std::max(mean_high, window / 20);
    }
  }
  const double mean = sum / static_cast<double>(samples.size());
  WARN("modern press (gain and bias x " << scale << "), last second: mean " << mean << " N, samples " << low << ".." << high << ", 20 ms means "
                                          << mean_low << ".." << mean_high);
  CHECK(mean == Approx(-10).margin(0.2));
  CHECK(high - low < 1.5);             // 0.1 N noise: about +-5 sigma over 1000 samples
  CHECK(mean_high - mean_low < 0.4);  // no oscillation beyond the noise's own spread
}

TEST_CASE("timing: settings the clocks cannot run are refused with one sentence", "[quick][timing]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto error_of = [](TimingOverrides o) { return timing_error(with_overrides(paper_timing(), o)); };
  CHECK(error_of({}) == "");
  CHECK(error_of({0.004, {}, {}}) == "");
  CHECK(timing_error(modern_timing()) == "");
  CHECK(timing_error(ideal_timing()) == "");
  CHECK_THAT(error_of({0.0015, {}, {}}), Catch::Contains("whole number of physics steps"));
  CHECK_THAT(error_of({-0.004, {}, {}}), Catch::Contains("--alter-period must be above 0"));
  CHECK_THAT(error_of({0.0, {}, {}}), Catch::Contains("--alter-period must be above 0"));
  CHECK_THAT(error_of({nan, {}, {}}), Catch::Contains("--alter-period"));
  CHECK_THAT(error_of({{}, 0.0005, {}}), Catch::Contains("--sensor-period must be at least the physics step"));
  CHECK_THAT(error_of({{}, nan, {}}), Catch::Contains("--sensor-period"));
  CHECK_THAT(error_of({{}, {}, -0.001}), Catch::Contains("--sensor-delay must be from 0"));
  CHECK_THAT(error_of({{}, {}, nan}), Catch::Contains("--sensor-delay"));
  CHECK_THROWS_WITH(parse_timing_ms("--alter-period", "nan"), Catch::Contains("expected a number of ms"));
  CHECK_THROWS_WITH(parse_timing_ms("--sensor-delay", "4ms"), Catch::Contains("got '4ms'"));
  CHECK_THROWS_WITH(parse_timing_ms("--sensor-delay", ""), Catch::Contains("--sensor-delay"));
  CHECK(parse_timing_ms("--alter-period", "4") == Approx(0.004));
  // A world is never built from them.
  RobotSettings bad;
  bad.timing = with_overrides(paper_timing(), TimingOverrides{0.0015, {}, {}});
  CHECK_THROWS_WITH(World(bad), Catch::Contains("whole number"));
  CHECK(with_overrides(paper_timing(), TimingOverrides{0.004, {}, 0.0}).name ==
        "paper alter-period=4ms sensor-delay=0ms");
}
