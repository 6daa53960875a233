// SPDX-License-Identifier: Apache-2.0
// One motion command and what each of its cycles asks of the VAL II controller (design §1: the monitor and VAL II's
// own motions above, the ALTER port and the joint set-points below). ruckig's style: a motion validates and may
// throw once, in start(); inside the cycle it returns a result and never throws. The controller, not the motion,
// checks what a cycle asks (the ALTER port's step limit, the inverse kinematics, the joints) and words the
// protective stop, once for every motion.
#pragma once

#include <cstdint>
#include <string>

#include "daemon/control/completion.h"
#include "daemon/control/stop_cause.h"
#include "sim/types.h"

namespace armmon::daemon {

class ValController;

/// Names one motion command of a control loop: 1, 2, ... in the order they were requested (0: none).
using MotionId = std::uint64_t;

/// How a motion ended: the outcome, the axis that decided (0..5 = x y z rx ry rz, or -1) and, for a protective
/// stop, its cause. `detail` is a static sentence of the motion's own, or nullptr: the controller words it.
struct Stop {
  Outcome outcome = Outcome::reached;
  int axis = -1;
  ProtectiveCause cause = ProtectiveCause::none;
  const char* detail = nullptr;
};

/// What one controller cycle of a motion asks for.
struct MotionResult {
  enum class Kind {
    alter,      ///< an ALTER offset in the tool frame T (the monitor's motions)
    set_point,  ///< a joint set-point for the end of the cycle (VAL II's own MOVE, MOVES and DELAY)
    finished,   ///< the motion ends this cycle (see stop); the arm holds where it was sent
  };
  Kind kind = Kind::finished;
  /// alter: m and rad in T. Cumulative: an increment the port adds to its offset; otherwise the offset itself,
  /// from the pose the motion started at (VAL II's cumulative and non-cumulative ALTER modes).
  Vector6 alter_T = Vector6::Zero();
  bool cumulative = true;
  JointVector q = JointVector::Zero();  ///< set_point: rad
  Stop stop;                            ///< finished

  static MotionResult alter(const Vector6& offset_T, bool cumulative) noexcept {
    MotionResult r;
    r.kind = Kind::alter;
    r.alter_T = offset_T;
    r.cumulative = cumulative;
    return r;
  }
  static MotionResult set_point(const JointVector& q) noexcept {
    MotionResult r;
    r.kind = Kind::set_point;
    r.q = q;
    return r;
  }
  static MotionResult finished(Outcome outcome, int axis = -1, ProtectiveCause cause = ProtectiveCause::none,
                               const char* detail = nullptr) noexcept {
    MotionResult r;
    r.stop = Stop{outcome, axis, cause, detail};
    return r;
  }
};

/// One motion command. The controller calls start() when the motion is handed to it, then cycle() at every
/// controller cycle until the motion finishes (its own stop, or a protective stop the controller raises on what the
/// cycle asked), then complete() once.
class Motion {
 public:
  virtual ~Motion() = default;
  /// Validates against the arm's present state; throws MotionError when the motion cannot start (nothing moved).
  virtual void start(ValController& controller) = 0;
  /// One controller cycle: what to send (an ALTER offset or a set-point), or that the motion ends. Never throws;
  /// allocation-free while the motion runs. May fill the controller's report (the sample it used, what it moved).
  virtual MotionResult cycle(ValController& controller, bool abort_requested) = 0;
  /// True for a motion the controller runs while a protective stop is latched (one that holds the arm, or backs
  /// it out of the stop's cause); any other motion is refused until the stop is cleared.
  virtual bool runs_while_stopped() const { return false; }
  /// True for a motion the controller runs while the gripper is open (docs/cell.md "The gripper"): one that holds
  /// the arm, or turns joint 6 alone (the open jaws clear the peg only as they turn about its axis). Any other is
  /// refused (gripper-open).
  virtual bool runs_with_gripper_open(const ValController& controller) const {
    (void)controller;
    return false;
  }
  /// The command's parameters in the paper's units as `name key=value ...` (for a trace's `# command` row), or
  /// empty. Called once when the motion starts, outside the control cycle: it may allocate.
  virtual std::string describe() const { return {}; }
  /// The controller sent this cycle's ALTER offset: the motion takes the step as made.
  virtual void accepted(ValController& controller) { (void)controller; }
  /// The motion has ended: fills the completion's measured fields (wrench, moved, displacement, cycles, times).
  /// The controller fills outcome, axis, cause and detail.
  virtual void complete(const ValController& controller, Completion& completion) const = 0;
};

}  // namespace armmon::daemon
