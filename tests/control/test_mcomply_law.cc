// SPDX-License-Identifier: Apache-2.0
// The MCOMPLY control law (daemon/control/mcomply_law.h), without Bullet or Guile.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "daemon/control/mcomply_law.h"

using armmon::Matrix6;
using armmon::Vector6;
using namespace armmon::daemon;

namespace {

constexpr double kT = 0.028;  // the VAL II ALTER period, s
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Vector6 v6(double a, double b, double c, double d, double e, double f) {
  return (Vector6() << a, b, c, d, e, f).finished();
}

bool near(const Vector6& a, const Vector6& b, double tol = 1e-15) { return (a - b).cwiseAbs().maxCoeff() <= tol; }

// The paper's round-peg call (mcomply #(1 1 1 .01 .01 .01) #(0 0 10 0 0 0) #(0 0 30 0 0 0) #(0 0 0 0 0 0)) in SI:
// 1 (mm/s)/N = 1e-3 (m/s)/N; 0.01 (deg/s)/(N·mm) = 0.01 * (pi/180) / 1e-3 (rad/s)/(N·m).
MComplyParameters paper_round_peg() {
  const double rot = 0.01 * (M_PI / 180) / 1e-3;
  MComplyParameters p;
  p.accommodation = accommodation_from_gains(v6(1e-3, 1e-3, 1e-3, rot, rot, rot));
  p.bias = v6(0, 0, 0.010, 0, 0, 0);
  p.threshold = v6(0, 0, 30, 0, 0, 0);
  return p;
}

MComplyStep step(const MComplyParameters& p, const MComplyState& s, const Vector6& f) {
  return mcomply_step(p, s, f, false, kT, false);
}

void check_holds(const MComplyStep& r, const MComplyState& s) {
  CHECK(r.alter == Vector6::Zero());
  CHECK(r.moved == s.moved);
}

}  // namespace

TEST_CASE("MCOMPLY bias alone moves at exactly the bias speed", "[quick][mcomply]") {
  MComplyParameters p;
  p.bias = v6(0, 0, 0.010, 0, 0, 0.02);
  validate(p);
  MComplyState s;
  for (int i = 0; i < 100; ++i) {
    const MComplyStep r = step(p, s, Vector6::Zero());
    REQUIRE(r.reason == StopReason::none);
    CHECK(near(r.alter, p.bias * kT));
    s = advance(s, r, kT);
  }
  CHECK(s.cycles == 100);
  CHECK(s.elapsed == Approx(2.8));
  CHECK(s.moved[2] == Approx(0.010 * 2.8).epsilon(1e-12));
  CHECK(s.moved[5] == Approx(0.02 * 2.8).epsilon(1e-12));
  CHECK(s.moved[0] == 0);
}

TEST_CASE("MCOMPLY speed is gain times force plus bias, component by component", "[quick][mcomply]") {
  MComplyParameters p;
  const Vector6 gain = v6(1e-3, 2e-3, 3e-3, 0.1, 0.2, 0.3);
  p.accommodation = accommodation_from_gains(gain);
  p.bias = v6(0.001, -0.002, 0.01, 0.0, 0.01, -0.01);
  const Vector6 f = v6(5, -4, -3, 0.2, -0.1, 0.05);
  MComplyState s;
  s.moved = v6(0.001, 0, 0, 0, 0, 0.01);
  const MComplyStep r = step(p, s, f);
  REQUIRE(r.reason == StopReason::none);
  CHECK(r.axis == -1);
  CHECK(r.cause == ProtectiveCause::none);
  const Vector6 v = gain.cwiseProduct(f) + p.bias;
  CHECK(near(r.alter, v * kT));
  CHECK(near(r.moved, s.moved + v * kT));

  const Matrix6 A = accommodation_from_gains(gain);
  CHECK(Vector6(A.diagonal()) == gain);
  CHECK((A - Matrix6(gain.asDiagonal())).norm() == 0);
}

TEST_CASE("MCOMPLY the paper's round peg: -10 N at the bottom cancels the bias", "[quick][mcomply]") {
  const MComplyParameters p = paper_round_peg();
  validate(p);
  MComplyState s;
  s.moved = v6(0, 0, 0.02, 0, 0, 0);

  // Free air: 10 mm/s down the hole.
  MComplyStep r = step(p, s, Vector6::Zero());
  CHECK(r.alter[2] == Approx(0.010 * kT));

  // At the bottom: the hole pushes back with -10 N, the arm stops moving but the command does not end ("hung").
  r = step(p, s, v6(0, 0, -10, 0, 0, 0));
  CHECK(r.reason == StopReason::none);
  CHECK(std::abs(r.alter[2]) < 1e-18);
  CHECK(r.moved == s.moved);

  // A harder hit backs off (a bounce)...
  r = step(p, s, v6(0, 0, -25, 0, 0, 0));
  CHECK(r.reason == StopReason::none);
  CHECK(r.alter[2] == Approx(-0.015 * kT));
  // ...and beyond 30 N the command ends on z.
  r = step(p, s, v6(0, 0, -30.5, 0, 0, 0));
  CHECK(r.reason == StopReason::force);
  CHECK(r.axis == 2);
  check_holds(r, s);

  // A chamfer's lateral force moves the peg toward the hole's centre, a torque tilts it.
  r = step(p, s, v6(-4, 2, 0, 0, 0.1, 0));
  CHECK(r.alter[0] == Approx(-4e-3 * kT));
  CHECK(r.alter[1] == Approx(2e-3 * kT));
  CHECK(r.alter[4] == Approx(0.1 * 0.01 * (M_PI / 180) / 1e-3 * kT));
}

TEST_CASE("MCOMPLY the bottom of the hole in a well-behaved loop hangs at 10 N", "[quick][mcomply]") {
  // The design's 1-D model with ideal timing (1 ms, no delay, the arm follows at once) and a 50 N/mm contact 5 mm
  // below the start: the force settles at -10 N, never reaches 30 N, and the timeout reports the hung arm.
  MComplyParameters p = paper_round_peg();
  p.timeout = 3;
  validate(p);
  const double T = 0.001, K = 50e3, bottom = 0.005;
  MComplyState s;
  MComplyStep r;
  double peak = 0, f = 0;
  for (int i = 0; i < 10000; ++i) {
    f = s.moved[2] > bottom ? -K * (s.moved[2] - bottom) : 0;
    peak = std::fmin(peak, f);
    r = mcomply_step(p, s, v6(0, 0, f, 0, 0, 0), false, T, false);
    if (r.reason != StopReason::none) break;
    s = advance(s, r, T);
  }
  CHECK(r.reason == StopReason::timeout);
  CHECK(f == Approx(-10).margin(1e-6));
  CHECK(peak > -30);
  CHECK(s.moved[2] == Approx(bottom + 10 / K).margin(1e-9));
}

TEST_CASE("MCOMPLY checks force before constraint, lower axes first, strictly, 0 unlimited", "[quick][mcomply]") {
  MComplyParameters p;
  p.bias = v6(0, 0, 0.01, 0, 0, 0);
  p.threshold = v6(0, 5, 0, 0, 1, 0);
  p.constraint = v6(0.01, 0, 0.05, 0, 0, 0);
  validate(p);
  MComplyState s;
  s.moved = v6(0.02, 0, 0, 0, 0, 0);  // already past the x constraint

  SECTION("force wins over constraint") {
    const MComplyStep r = step(p, s, v6(0, 6, 0, 0, 0, 0));
    CHECK(r.reason == StopReason::force);
    CHECK(r.axis == 1);
  }
  SECTION("the lowest tripped axis is reported") {
    const MComplyStep r = step(p, s, v6(0, -6, 0, 0, 2, 0));
    CHECK(r.reason == StopReason::force);
    CHECK(r.axis == 1);
    const MComplyStep r4 = step(p, s, v6(0, 0, 0, 0, -2, 0));
    CHECK(r4.axis == 4);
  }
  SECTION("equal to the threshold is not a stop; the constraint then ends it") {
    const MComplyStep r = step(p, s, v6(0, 5, 0, 0, -1, 0));
    CHECK(r.reason == StopReason::constraint);
    CHECK(r.axis == 0);
    check_holds(r, s);
  }
  SECTION("threshold and constraint 0 are unlimited") {
    MComplyState free;
    free.moved = v6(0, 100, 0, 0, 0, 0);
    p.deviation_limit[1] = 1000;
    const MComplyStep r = step(p, free, v6(1e6, 0, -1e6, 0, 0, 1e6));
    CHECK(r.reason == StopReason::none);
  }
  SECTION("equal to the constraint is not a stop") {
    MComplyState at;
    at.moved = v6(0.01, 0, -0.05, 0, 0, 0);
    CHECK(step(p, at, Vector6::Zero()).reason == StopReason::none);
    at.moved[2] = -0.0500001;
    const MComplyStep r = step(p, at, Vector6::Zero());
    CHECK(r.reason == StopReason::constraint);
    CHECK(r.axis == 2);
  }
}

TEST_CASE("MCOMPLY a position-guarded move overshoots by at most one increment", "[quick][mcomply]") {
  MComplyParameters p;
  p.bias = v6(0, 0, -0.013, 0, 0, 0);
  p.constraint = v6(0, 0, 0.005, 0, 0, 0);
  validate(p);
  MComplyState s;
  MComplyStep r;
  for (int i = 0; i < 1000; ++i) {
    r = step(p, s, Vector6::Zero());
    if (r.reason != StopReason::none) break;
    s = advance(s, r, kT);
  }
  REQUIRE(r.reason == StopReason::constraint);
  CHECK(r.axis == 2);
  CHECK(std::abs(s.moved[2]) > 0.005);
  CHECK(std::abs(s.moved[2]) <= 0.005 + 0.013 * kT + 1e-15);
  CHECK(s.cycles == 14);  // 14 increments of 0.364 mm: the first past 5 mm
  check_holds(r, s);
}

TEST_CASE("MCOMPLY timeout ends a hung command, 0 means none", "[quick][mcomply]") {
  MComplyParameters p;
  p.timeout = 1.0;
  validate(p);
  MComplyState s;
  MComplyStep r;
  for (int i = 0; i < 1000; ++i) {
    r = step(p, s, Vector6::Zero());
    if (r.reason != StopReason::none) break;
    s = advance(s, r, kT);
  }
  CHECK(r.reason == StopReason::timeout);
  CHECK(r.axis == -1);
  CHECK(s.cycles == 36);  // 36 * 28 ms = 1.008 s is the first elapsed >= 1 s
  CHECK(s.elapsed >= 1.0);

  // The timeout comes after the force and constraint checks.
  p.threshold = v6(1, 0, 0, 0, 0, 0);
  CHECK(step(p, s, v6(2, 0, 0, 0, 0, 0)).reason == StopReason::force);

  p.timeout = 0;
  MComplyState old;
  old.elapsed = 1e6;
  CHECK(step(p, old, Vector6::Zero()).reason == StopReason::none);
}

TEST_CASE("MCOMPLY off-diagonal accommodation moves another axis", "[quick][mcomply]") {
  // Edge following: pressing down on z slides along x.
  MComplyParameters p;
  p.accommodation(0, 2) = 1e-3;
  validate(p);
  const MComplyStep r = step(p, MComplyState{}, v6(0, 0, -10, 0, 0, 0));
  CHECK(near(r.alter, v6(-0.01 * kT, 0, 0, 0, 0, 0)));
}

TEST_CASE("MCOMPLY max_speed clips each axis", "[quick][mcomply]") {
  MComplyParameters p;
  p.accommodation = accommodation_from_gains(Vector6::Constant(1e-3));
  p.bias = v6(0.1, -0.1, 0.01, 0, 0, 0.5);
  p.max_speed = v6(0.02, 0.02, 0.02, 0, 0, 0.1);
  validate(p);
  const MComplyStep r = step(p, MComplyState{}, v6(0, 0, 0, 0, 0, 0));
  CHECK(near(r.alter, v6(0.02 * kT, -0.02 * kT, 0.01 * kT, 0, 0, 0.1 * kT)));
  // Axis 3 has no limit.
  const MComplyStep big = step(p, MComplyState{}, v6(0, 0, 0, 100, 0, 0));
  CHECK(big.alter[3] == Approx(0.1 * kT));
}

TEST_CASE("MCOMPLY spring mode takes each offset from the nominal pose", "[quick][mcomply]") {
  MComplyParameters p;
  p.cumulative = false;
  p.accommodation = accommodation_from_gains(v6(1e-4, 1e-4, 1e-4, 0, 0, 0));  // compliance, m/N
  p.bias = v6(0, 0, 0.002, 0, 0, 0);                                           // offset, m
  p.threshold = v6(0, 0, 30, 0, 0, 0);
  validate(p);
  MComplyState s;
  for (int i = 0; i < 5; ++i) {
    const MComplyStep r = step(p, s, v6(0, 0, -5, 0, 0, 0));
    REQUIRE(r.reason == StopReason::none);
    CHECK(r.alter[2] == Approx(0.002 - 5e-4));  // the same offset every cycle: no accumulation
    CHECK(r.moved == r.alter);
    s = advance(s, r, kT);
  }
  // The period does not matter in spring mode.
  CHECK(mcomply_step(p, s, v6(0, 0, -5, 0, 0, 0), false, 0.001, false).alter == s.moved);
  // A stop holds the last offset rather than snapping back to the nominal pose.
  const MComplyStep r = step(p, s, v6(0, 0, -31, 0, 0, 0));
  CHECK(r.reason == StopReason::force);
  CHECK(r.alter == s.moved);
  CHECK(r.moved == s.moved);
}

TEST_CASE("MCOMPLY abort, non-finite and saturated samples stop in that order", "[quick][mcomply]") {
  const MComplyParameters p = paper_round_peg();
  MComplyState s;
  s.moved = v6(0, 0, 0.01, 0, 0, 0);
  const Vector6 nan_f = v6(0, 0, 0, kNaN, 0, 0);

  MComplyStep r = mcomply_step(p, s, nan_f, true, kT, true);
  CHECK(r.reason == StopReason::abort);
  CHECK(r.cause == ProtectiveCause::none);
  check_holds(r, s);

  r = mcomply_step(p, s, nan_f, true, kT, false);
  CHECK(r.reason == StopReason::protective_stop);
  CHECK(r.cause == ProtectiveCause::non_finite);
  CHECK(r.axis == 3);
  check_holds(r, s);

  r = mcomply_step(p, s, v6(0, kInf, 0, 0, 0, 0), false, kT, false);
  CHECK(r.cause == ProtectiveCause::non_finite);
  CHECK(r.axis == 1);

  // A saturated sample stops before the force check would.
  r = mcomply_step(p, s, v6(0, 0, -120, 0, 0, 0), true, kT, false);
  CHECK(r.reason == StopReason::protective_stop);
  CHECK(r.cause == ProtectiveCause::sensor_range);
  CHECK(r.axis == -1);
  check_holds(r, s);

  // A bad period is caught rather than producing a NaN offset.
  for (const double T : {0.0, -kT, kNaN, kInf}) {
    r = mcomply_step(p, s, Vector6::Zero(), false, T, false);
    CHECK(r.reason == StopReason::protective_stop);
    CHECK(r.cause == ProtectiveCause::non_finite);
  }
}

TEST_CASE("MCOMPLY protective stops: deviation and non-finite output", "[quick][mcomply]") {
  MComplyParameters p;
  p.bias = v6(0, 0, 0, 0, 0.2, 0);
  p.deviation_limit = v6(0.1, 0.1, 0.1, 0.5, 0.5, 0.5);
  validate(p);
  MComplyState s;
  s.moved = v6(0, 0, 0, 0, 0.5 - 0.2 * kT, 0);  // the next increment lands exactly on the limit: allowed
  MComplyStep r = step(p, s, Vector6::Zero());
  CHECK(r.reason == StopReason::none);
  s = advance(s, r, kT);
  r = step(p, s, Vector6::Zero());
  CHECK(r.reason == StopReason::protective_stop);
  CHECK(r.cause == ProtectiveCause::deviation);
  CHECK(r.axis == 4);
  check_holds(r, s);

  // Spring mode: an offset beyond the limit is refused, the last one held.
  MComplyParameters spring;
  spring.cumulative = false;
  spring.accommodation = accommodation_from_gains(Vector6::Constant(1e-3));
  MComplyState at;
  at.moved = v6(0, 0, 0.05, 0, 0, 0);
  r = step(spring, at, v6(0, 0, 101, 0, 0, 0));
  CHECK(r.cause == ProtectiveCause::deviation);
  CHECK(r.axis == 2);
  CHECK(r.alter == at.moved);

  // Finite inputs can still overflow.
  MComplyParameters huge;
  huge.accommodation(5, 5) = 1e300;
  r = step(huge, MComplyState{}, v6(0, 0, 0, 0, 0, 1e10));
  CHECK(r.reason == StopReason::protective_stop);
  CHECK(r.cause == ProtectiveCause::non_finite);
  CHECK(r.axis == 5);
  CHECK(r.alter == Vector6::Zero());
}

TEST_CASE("MCOMPLY validate names the parameter and the axis", "[quick][mcomply]") {
  using Catch::Matchers::Contains;
  auto with = [](auto change) {
    MComplyParameters p;
    change(p);
    return p;
  };
  CHECK_NOTHROW(validate(MComplyParameters()));
  CHECK_NOTHROW(validate(paper_round_peg()));

  CHECK_THROWS_WITH(validate(with([](auto& p) { p.accommodation(1, 4) = kNaN; })),
                    Contains("accommodation[y, ry]") && Contains("finite"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.bias[4] = kInf; })), Contains("bias[ry]"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.threshold[2] = -1; })),
                    Contains("threshold[z]") && Contains(">= 0") && Contains("-1"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.threshold[5] = kNaN; })), Contains("threshold[rz]"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.constraint[3] = -0.1; })), Contains("constraint[rx]"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.max_speed[0] = -1; })), Contains("max_speed[x]"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.timeout = -1; })), Contains("timeout"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.timeout = kNaN; })), Contains("timeout"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.deviation_limit[5] = 0; })), Contains("deviation_limit[rz]"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.deviation_limit[1] = kInf; })), Contains("deviation_limit[y]"));
  CHECK_THROWS_WITH(validate(with([](auto& p) { p.constraint[2] = 0.2; })),
                    Contains("constraint[z]") && Contains("deviation_limit[z]"));
  CHECK_THROWS_AS(validate(with([](auto& p) { p.threshold[0] = -1; })), std::invalid_argument);
  CHECK_NOTHROW(validate(with([](auto& p) { p.constraint[2] = 0.099; })));
}

TEST_CASE("MCOMPLY reasons and causes have names", "[quick][mcomply]") {
  CHECK(std::strcmp(to_string(StopReason::none), "none") == 0);
  CHECK(std::strcmp(to_string(StopReason::force), "force") == 0);
  CHECK(std::strcmp(to_string(StopReason::constraint), "constraint") == 0);
  CHECK(std::strcmp(to_string(StopReason::timeout), "timeout") == 0);
  CHECK(std::strcmp(to_string(StopReason::abort), "abort") == 0);
  CHECK(std::strcmp(to_string(StopReason::protective_stop), "protective-stop") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::none), "none") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::sensor_range), "sensor-range") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::deviation), "deviation") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::non_finite), "non-finite") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::joint_limit), "joint-limit") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::singularity), "singularity") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::unreachable), "unreachable") == 0);
  CHECK(std::strcmp(to_string(ProtectiveCause::offset_limit), "offset-limit") == 0);
  CHECK(std::strcmp(to_string(static_cast<StopReason>(99)), "unknown") == 0);
}
