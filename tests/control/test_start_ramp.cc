// SPDX-License-Identifier: Apache-2.0
// MCOMPLY's ramped start (MComplyParameters::start_ramp, docs/mcomply.md): the commanded speed profile of the law
// alone, the same travel under every ALTER period, and on the real cell (Bullet, the wrist's spring with its 1.5 kg
// payload) a start that rings the payload less than the paper's step, so that a push does not stop on its own ring.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/mcomply_law.h"
#include "daemon/control/units.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

MComplyParameters pure_bias(double speed, double ramp) {
  MComplyParameters p;
  p.bias << speed, 0, 0, 0, 0, 0;
  p.start_ramp << ramp, 0, 0, 0, 0, 0;
  return p;
}

// The travel (m) after `seconds` of a pure bias under the given period: the sum of the commanded increments.
double travel(const MComplyParameters& p, double period, double seconds) {
  MComplyState s;
  while (s.elapsed < seconds - 1e-12) {
    const MComplyStep r = mcomply_step(p, s, Vector6::Zero(), false, period, false);
    REQUIRE(r.reason == StopReason::none);
    s = advance(s, r, period);
  }
  return s.moved[0];
}

}  // namespace

TEST_CASE("MCOMPLY start ramp: the bias rises linearly over the ramp, then holds", "[quick][mcomply]") {
  const double T = 0.001, ramp = 0.040, v = 0.030;
  const MComplyParameters p = pure_bias(v, ramp);
  MComplyState s;
  double previous = 0;
  for (int i = 0; i < 60; ++i) {
    const MComplyStep r = mcomply_step(p, s, Vector6::Zero(), false, T, false);
    REQUIRE(r.reason == StopReason::none);
    const double speed = r.alter[0] / T;
    // The cycle's mean of v min(1, t / ramp): (t0 + T / 2) / ramp of v while rising, all of it after.
    const double t0 = i * T;
    const double expected = t0 + T <= ramp ? v * (t0 + T / 2) / ramp : v;
    CHECK(speed == Approx(expected).epsilon(1e-9));
    CHECK(speed >= previous * (1 - 1e-12));  // never falling, never faster than the bias
    CHECK(speed <= v * (1 + 1e-12));
    previous = speed;
    s = advance(s, r, T);
  }
  // The travel is the ramp's integral: v t^2 / (2 ramp) during it, v (t - ramp / 2) after it.
  CHECK(s.moved[0] == Approx(v * (0.060 - ramp / 2)).epsilon(1e-9));
  CHECK(start_ramp_share(ramp, 0.010, 0.002) == Approx(0.011 / ramp).epsilon(1e-12));
  // Across the ramp's end: part of the cycle rising, part at full speed.
  CHECK(start_ramp_share(ramp, 0.039, 0.002) == Approx(((0.041 - ramp / 2) - 0.039 * 0.039 / (2 * ramp)) / 0.002));
  CHECK(start_ramp_share(0, 0.0, 0.001) == 1);
}

TEST_CASE("MCOMPLY start ramp: the same travel under every ALTER period, and 0 is the paper's step", "[quick][mcomply]") {
  const double ramp = 0.040, v = 0.020;
  for (const double period : {0.001, 0.004, 0.008, 0.016, 0.028}) {
    // Whole cycles: 0.112 s is 4 cycles of 28 ms and a whole number at every other period too.
    CHECK(travel(pure_bias(v, ramp), period, 0.112) == Approx(v * (0.112 - ramp / 2)).epsilon(1e-9));
  }
  // No ramp: bit for bit the step (the paper's scripts and the reproduction do not change).
  MComplyParameters step = pure_bias(v, 0);
  MComplyParameters none;
  none.bias = step.bias;
  MComplyState s;
  for (int i = 0; i < 5; ++i) {
    const MComplyStep a = mcomply_step(step, s, Vector6::Constant(0.3), false, 0.028, false);
    const MComplyStep b = mcomply_step(none, s, Vector6::Constant(0.3), false, 0.028, false);
    CHECK(a.alter == b.alter);
    CHECK(a.alter[0] == v * 0.028);
    s = advance(s, a, 0.028);
  }
  // Each axis its own ramp: z ramps over 10 ms, y steps.
  MComplyParameters axes;
  axes.bias << 0, v, v, 0, 0, 0;
  axes.start_ramp << 0, 0, 0.010, 0, 0, 0;
  const MComplyStep a1 = mcomply_step(axes, MComplyState{}, Vector6::Zero(), false, 0.001, false);
  CHECK(a1.alter[1] == v * 0.001);
  CHECK(a1.alter[2] / 0.001 == Approx(v * 0.05));
  // The compliant term is not ramped: only the bias starts gently.
  MComplyParameters compliant = pure_bias(v, ramp);
  compliant.accommodation = accommodation_from_gains(Vector6::Constant(1e-3));
  const MComplyStep first = mcomply_step(compliant, MComplyState{}, Vector6::Constant(2.0), false, 0.001, false);
  CHECK(first.alter[1] / 0.001 == Approx(2e-3));
  CHECK(first.alter[0] / 0.001 == Approx(2e-3 + v * 0.0005 / ramp));
  // Spring mode ramps the offset: its value at the cycle's end.
  MComplyParameters spring = pure_bias(v, ramp);
  spring.cumulative = false;
  const MComplyStep sp = mcomply_step(spring, MComplyState{}, Vector6::Zero(), false, 0.010, false);
  CHECK(sp.alter[0] == Approx(v * 0.25));
}

TEST_CASE("MCOMPLY start ramp: a negative or non-finite ramp is refused by name", "[quick][mcomply]") {
  MComplyParameters p;
  p.start_ramp[2] = -0.01;
  CHECK_THROWS_WITH(validate(p), Catch::Contains("start_ramp[z] must be finite and >= 0"));
  p.start_ramp[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(validate(p), std::invalid_argument);
  p.start_ramp[2] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(validate(p), std::invalid_argument);
  p.start_ramp[2] = 0.04;
  CHECK_NOTHROW(validate(p));
}

namespace {

struct StartRing {
  double peak = 0;    // N: the largest |f_x| the monitor's samples read over the start
  Completion done;
};

// A push across the tool in free air under modern timing (1 ms loop), from a payload at rest on its spring: the
// sensor reads only the wrist spring's force on the payload, i.e. the start's ring. threshold_N = 0: none, run for
// `seconds`.
StartRing free_air_start(double speed, double ramp, double threshold_N, double seconds) {
  RobotSettings settings;
  settings.timing = modern_timing();
  settings.cell.start_height = 0.060;
  World world(settings);
  test::hold(world, 0.25);
  world.cell.sensor().tare(6);
  MComplyParameters p = pure_bias(speed, ramp);
  p.threshold << threshold_N, 0, 0, 0, 0, 0;
  p.timeout = seconds;
  StartRing out;
  out.done = test::run_motion(world, std::make_unique<MComplyMotion>(p, Pose::Identity()), [&] {
    out.peak = std::max(out.peak, std::abs(world.controller.report().sample_C[0]));
  });
  return out;
}

}  // namespace

TEST_CASE("MCOMPLY start ramp: a ramped start rings the real payload less than the step", "[sim][mcomply]") {
  // 30 mm/s across the tool, about the speed of a fast push to the corner under modern timing. The ramp is
  // one period of the payload on the tip's lateral spring, 2 pi sqrt(m / K), m 1.5 kg, K 37 N/mm.
  const double v = 0.030, ramp = 2 * M_PI * std::sqrt(1.5 / 37e3);
  const StartRing step = free_air_start(v, 0, 0, 0.3);
  const StartRing ramped = free_air_start(v, ramp, 0, 0.3);
  WARN("free-air start at 30 mm/s across the tool, modern timing: peak |fx| " << step.peak << " N with a step, "
                                                                              << ramped.peak << " N with a "
                                                                              << ramp * 1000 << " ms ramp");
  CHECK(step.done.outcome == Outcome::timeout);
  CHECK(ramped.done.outcome == Outcome::timeout);
  // A step rings by up to v sqrt(K m) (7 N at the tip's 37 N/mm; less with the wrist's damping and the servo's lag);
  // the ramp by at most 2 m v / ramp (2.2 N), and for the mode of its period not at all.
  CHECK(step.peak > 2.5);
  CHECK(ramped.peak < 2 * 1.5 * v / ramp + 0.3);
  CHECK(ramped.peak < 0.5 * step.peak);
  // What that means for a command: with a stop at 4 N (half the strategy's 8 N corner force), the step
  // stops on its own ring within the ring's first period; the ramped push runs on.
  const StartRing step_stop = free_air_start(v, 0, 0.5 * 8, 0.3);
  const StartRing ramped_stop = free_air_start(v, ramp, 0.5 * 8, 0.3);
  CHECK(ramped_stop.done.outcome == Outcome::timeout);
  if (step.peak > 4.0) {
    CHECK(step_stop.done.outcome == Outcome::force);
    CHECK(step_stop.done.elapsed < ramp);
  }
}
