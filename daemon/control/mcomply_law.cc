// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/mcomply_law.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace armmon::daemon {
namespace {

constexpr const char* kAxis[6] = {"x", "y", "z", "rx", "ry", "rz"};

[[noreturn]] void fail(const char* parameter, int axis, const char* requirement, double value) {
  char buffer[200];
  if (axis >= 0) {
    std::snprintf(buffer, sizeof buffer, "mcomply: %s[%s] must be %s (got %g)", parameter, kAxis[axis], requirement,
                  value);
  } else {
    std::snprintf(buffer, sizeof buffer, "mcomply: %s must be %s (got %g)", parameter, requirement, value);
  }
  throw std::invalid_argument(buffer);
}

void check_finite(const Vector6& v, const char* parameter) {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(v[i])) fail(parameter, i, "finite", v[i]);
  }
}

void check_non_negative(const Vector6& v, const char* parameter) {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0) fail(parameter, i, "finite and >= 0", v[i]);
  }
}

// The command that keeps the arm where it is: no increment (dashpot), or the last offset again (spring).
Vector6 hold(const MComplyParameters& p, const MComplyState& s) noexcept {
  return p.cumulative ? Vector6::Zero() : s.moved;
}

}  // namespace

void validate(const MComplyParameters& p) {
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      if (!std::isfinite(p.accommodation(r, c))) {
        char name[48];
        std::snprintf(name, sizeof name, "accommodation[%s, %s]", kAxis[r], kAxis[c]);
        fail(name, -1, "finite", p.accommodation(r, c));
      }
    }
  }
  check_finite(p.bias, "bias");
  check_non_negative(p.threshold, "threshold");
  check_non_negative(p.constraint, "constraint");
  check_non_negative(p.max_speed, "max_speed");
  if (!std::isfinite(p.timeout) || p.timeout < 0) fail("timeout", -1, "finite and >= 0 s", p.timeout);
  check_non_negative(p.start_ramp, "start_ramp");
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(p.deviation_limit[i]) || p.deviation_limit[i] <= 0) {
      fail("deviation_limit", i, "finite and > 0", p.deviation_limit[i]);
    }
  }
  // A constraint at or past the protective limit could only ever end in a protective stop.
  for (int i = 0; i < 6; ++i) {
    if (p.constraint[i] > 0 && p.constraint[i] >= p.deviation_limit[i]) {
      char requirement[80];
      std::snprintf(requirement, sizeof requirement, "below deviation_limit[%s] = %g", kAxis[i], p.deviation_limit[i]);
      fail("constraint", i, requirement, p.constraint[i]);
    }
  }
}

Matrix6 accommodation_from_gains(const Vector6& gain) noexcept { return gain.asDiagonal(); }

double start_ramp_share(double ramp, double elapsed, double period) noexcept {
  if (!(ramp > 0)) return 1;
  // The ramp's integral from the start: t^2 / (2 ramp) while it rises, t - ramp / 2 once at full speed.
  const auto travelled = [ramp](double t) { return t < ramp ? t * t / (2 * ramp) : t - ramp / 2; };
  return (travelled(elapsed + period) - travelled(elapsed)) / period;
}

MComplyStep mcomply_step(const MComplyParameters& p, const MComplyState& state, const Vector6& f,
                         bool sample_saturated, double period, bool abort_requested) noexcept {
  MComplyStep out;
  out.alter = hold(p, state);
  out.moved = state.moved;
  const auto stop = [&out](StopReason reason, int axis, ProtectiveCause cause) {
    out.reason = reason;
    out.axis = axis;
    out.cause = cause;
    return out;
  };

  if (abort_requested) return stop(StopReason::abort, -1, ProtectiveCause::none);
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(f[i])) return stop(StopReason::protective_stop, i, ProtectiveCause::non_finite);
  }
  if (!std::isfinite(period) || !(period > 0)) {
    return stop(StopReason::protective_stop, -1, ProtectiveCause::non_finite);
  }
  if (sample_saturated) return stop(StopReason::protective_stop, -1, ProtectiveCause::sensor_range);

  // The paper's guards: force first, then the position already commanded; strict, so equality does not stop.
  for (int i = 0; i < 6; ++i) {
    if (p.threshold[i] > 0 && std::abs(f[i]) > p.threshold[i]) {
      return stop(StopReason::force, i, ProtectiveCause::none);
    }
  }
  for (int i = 0; i < 6; ++i) {
    if (p.constraint[i] > 0 && std::abs(state.moved[i]) > p.constraint[i]) {
      return stop(StopReason::constraint, i, ProtectiveCause::none);
    }
  }
  if (p.timeout > 0 && state.elapsed >= p.timeout) return stop(StopReason::timeout, -1, ProtectiveCause::none);

  Vector6 v = p.accommodation * f;
  for (int i = 0; i < 6; ++i) {
    const double ramp = p.start_ramp[i];
    const double share = p.cumulative ? start_ramp_share(ramp, state.elapsed, period)
                                      : (ramp > 0 ? std::fmin(1.0, (state.elapsed + period) / ramp) : 1.0);
    v[i] += share * p.bias[i];
  }
  for (int i = 0; i < 6; ++i) {
    if (p.max_speed[i] > 0) v[i] = std::fmax(-p.max_speed[i], std::fmin(p.max_speed[i], v[i]));
  }

  // Spring mode multiplies by 1 s: the same numbers read as a compliance (m/N) and an offset (m).
  const Vector6 alter = p.cumulative ? Vector6(v * period) : v;
  const Vector6 moved = p.cumulative ? Vector6(state.moved + alter) : alter;

  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(alter[i]) || !std::isfinite(moved[i])) {
      return stop(StopReason::protective_stop, i, ProtectiveCause::non_finite);
    }
  }
  for (int i = 0; i < 6; ++i) {
    if (std::abs(moved[i]) > p.deviation_limit[i]) {
      return stop(StopReason::protective_stop, i, ProtectiveCause::deviation);
    }
  }

  out.alter = alter;
  out.moved = moved;
  return out;
}

MComplyState advance(const MComplyState& state, const MComplyStep& step, double period) noexcept {
  MComplyState next;
  next.moved = step.moved;
  next.cycles = state.cycles + 1;
  next.elapsed = state.elapsed + period;
  return next;
}

}  // namespace armmon::daemon
