// SPDX-License-Identifier: Apache-2.0
// The MCOMPLY control law (paper §II; design §1, §5) as a pure, allocation-free function of one ALTER cycle:
// (parameters, state, latest wrench sample) -> (offset for the ALTER port, stop reason or none).
//
// ruckig/libfranka style: validate() the parameters once when the command is accepted (it throws); mcomply_step()
// never throws or allocates and reports everything through its result.
//
// Frame and signs: every vector is in the compliance frame C, order (x y z rx ry rz); wrenches are those the
// environment exerts on the peg (design §3), so with tool +z along the insertion the hole's bottom reads fz < 0.
// The paper's round peg: bias +10 mm/s on z, gain 1 (mm/s)/N; at the bottom fz = -10 N gives v_z = 0.
#pragma once

#include <cstdint>

#include "daemon/control/stop_cause.h"
#include "sim/types.h"

namespace armmon::daemon {

/// The parameters of one MCOMPLY command, SI, all in the compliance frame C, order (x y z rx ry rz).
struct MComplyParameters {
  /// Maps the wrench to a velocity: v = accommodation * f + bias. Units (m/s)/N, (m/s)/(N·m), (rad/s)/N and
  /// (rad/s)/(N·m) by block. The paper's gain vector is its diagonal (see accommodation_from_gains); off-diagonal
  /// terms let a force move another axis (Starr's edge following). In spring mode read as a compliance: m/N etc.
  Matrix6 accommodation = Matrix6::Zero();
  /// Velocity added every cycle, m/s and rad/s (spring mode: an offset, m and rad). Any sign.
  Vector6 bias = Vector6::Zero();
  /// Force guard, N and N·m: the command stops when |f_i| > threshold_i. 0 = unlimited; >= 0.
  Vector6 threshold = Vector6::Zero();
  /// Position guard, m and rad: the command stops when |moved_i| > constraint_i. 0 = unlimited; >= 0 and, where set,
  /// below deviation_limit_i.
  Vector6 constraint = Vector6::Zero();
  /// Per-axis clip of |v_i|, m/s and rad/s (spring mode: of the offset, m and rad). 0 = unlimited; >= 0.
  Vector6 max_speed = Vector6::Zero();
  /// true: dashpot, the offsets accumulate (the paper's mode). false: spring, each cycle's offset is taken afresh
  /// from the nominal pose (see mcomply_step).
  bool cumulative = true;
  /// s of simulated time from the start of the command; the command stops with `timeout` once elapsed >= timeout.
  /// 0 = none; >= 0.
  double timeout = 60;
  /// s, per axis: bias_i ramps linearly from 0 to its value over start_ramp_i from the command's start, instead of
  /// starting as a step (the paper's). A step to speed v rings the payload on the wrist's spring by up to
  /// v sqrt(K m); a ramp over T_r is a constant acceleration v / T_r, whose ring is at most 2 m v / T_r whatever the
  /// spring (and none for a mode whose period is T_r). 0 = a step (the default); >= 0 and finite. Each cycle commands
  /// the ramp's integral over the cycle, so the travel is the same under every period (see mcomply_step).
  Vector6 start_ramp = Vector6::Zero();
  /// Protective limit, m and rad: a commanded |moved_i| beyond it is a protective stop (deviation) and is not sent.
  /// Each > 0 and finite: a protective limit cannot be switched off by a 0, only set wide.
  Vector6 deviation_limit = (Vector6() << 0.1, 0.1, 0.1, 0.5, 0.5, 0.5).finished();
};

/// Checks the parameters once, before the command starts. Throws std::invalid_argument whose message names the
/// parameter and the axis, e.g. "mcomply: threshold[z] must be finite and >= 0 (got -1)": NaN or infinity anywhere,
/// a negative threshold, constraint, max_speed or timeout, a deviation_limit <= 0, a constraint at or beyond its
/// deviation_limit.
void validate(const MComplyParameters& parameters);

/// The diagonal accommodation of the paper's gain vector ((m/s)/N and (rad/s)/(N·m) per axis).
Matrix6 accommodation_from_gains(const Vector6& gain) noexcept;

/// What the law carries from cycle to cycle. Start from the default (nothing moved) at the command's start.
struct MComplyState {
  /// The commanded offset so far, m and rad, in C: in cumulative mode the sum of the increments, in spring mode
  /// the last offset from the nominal pose.
  Vector6 moved = Vector6::Zero();
  /// ALTER cycles run so far.
  std::int64_t cycles = 0;
  /// s of simulated time since the command started.
  double elapsed = 0;
};

/// The result of one ALTER cycle.
struct MComplyStep {
  /// What to send to the ALTER port this cycle, m and rad, in C. Cumulative mode: the increment v * T (the port
  /// accumulates it); spring mode: the offset from the nominal pose. On a stop it holds the arm: zero in cumulative
  /// mode, state.moved (the last offset) in spring mode.
  Vector6 alter = Vector6::Zero();
  /// The commanded offset after this cycle, m and rad, in C (state.moved on a stop).
  Vector6 moved = Vector6::Zero();
  /// none while the command runs.
  StopReason reason = StopReason::none;
  /// The axis (0..5 = x y z rx ry rz) that tripped a force, constraint, deviation or non-finite stop; -1 otherwise.
  int axis = -1;
  /// Set for protective_stop, none otherwise.
  ProtectiveCause cause = ProtectiveCause::none;
};

/// One ALTER cycle of period T (s). wrench_C is the latest sample the monitor has (possibly stale), already moved
/// to C: N and N·m, environment on peg. Checks, in order, each ending the command:
///   1. abort_requested                              -> abort
///   2. a non-finite wrench, or a T that is not finite and positive -> protective_stop(non_finite)
///      (axis: the first non-finite wrench axis, -1 for a bad T)
///   3. sample_saturated                             -> protective_stop(sensor_range)
///   4. |f_i| > threshold_i, lowest axis first        -> force        (strict; threshold_i = 0: unlimited)
///   5. |state.moved_i| > constraint_i, lowest first  -> constraint   (strict; 0: unlimited)
///   6. state.elapsed >= timeout                     -> timeout      (0: none)
/// Otherwise v_i = (accommodation * f)_i + r_i bias_i, each |v_i| clipped to max_speed_i where set, and
///   cumulative: alter = v * T, moved = state.moved + v * T   (a dashpot: the port accumulates the increments)
///   spring:     alter = moved = v * (1 s)                    (accommodation read as a compliance in m/N, bias as an
///                                                             offset in m, both from the nominal pose)
/// where r_i = start_ramp_share(start_ramp_i, elapsed, period) in cumulative mode (the ramp's mean over the cycle)
/// and min(1, (elapsed + period) / start_ramp_i) in spring mode (its value at the cycle's end); 1 with no ramp;
/// then 7. a non-finite alter or moved -> protective_stop(non_finite); 8. |moved_i| > deviation_limit_i ->
/// protective_stop(deviation). The constraint is checked on the offset already commanded, so a position-guarded
/// move overshoots its constraint by at most one cycle's increment.
/// Never throws, never allocates; assumes validate(parameters) passed.
MComplyStep mcomply_step(const MComplyParameters& parameters, const MComplyState& state, const Vector6& wrench_C,
                         bool sample_saturated, double period, bool abort_requested) noexcept;

/// The mean over the cycle [elapsed, elapsed + period] of the start ramp min(1, t / ramp) (1 when ramp is 0): the
/// share of the bias a dashpot cycle commands, so that the offsets sum to the ramp's integral, t^2 / (2 ramp) up to
/// the ramp's end and t - ramp / 2 after it, under every period. Assumes period > 0.
double start_ramp_share(double ramp, double elapsed, double period) noexcept;

/// The state for the next cycle: moved from the step, one more cycle, `period` (s) more elapsed.
MComplyState advance(const MComplyState& state, const MComplyStep& step, double period) noexcept;

}  // namespace armmon::daemon
