// SPDX-License-Identifier: Apache-2.0
// VAL II's own motions: MOVES (a straight line of the tool, which may stop on a force: Will's guarded move), MOVE
// (joint-interpolated) and DELAY. Each cycle returns a joint set-point the controller checks and sends; each reads
// the wrist sensor too, so that every cycle's report carries that cycle's sample.
#pragma once

#include <cstdint>
#include <vector>

#include "daemon/control/monitor_sample.h"
#include "daemon/control/motion.h"
#include "daemon/control/val_controller.h"

namespace armmon::daemon {

/// A straight-line move of the tool (VAL II's MOVES) that may stop on a force (a guarded move).
class StraightMove : public Motion {
 public:
  /// thresholds_C in N and N·m (0 = none; all zero: a plain MOVES); X_TC the frame they are checked in.
  StraightMove(const Pose& X_WT_target, const Vector6& thresholds_C, const Pose& X_TC, double timeout = 0);
  void start(ValController& controller) override;
  MotionResult cycle(ValController& controller, bool abort_requested) override;
  void complete(const ValController& controller, Completion& completion) const override;
  std::string describe() const override;

 private:
  Pose X_WT_target_;
  Vector6 thresholds_C_;
  Pose X_TC_;
  double timeout_;
  std::vector<JointVector> path_;  // one set-point per cycle, checked before the start
  std::size_t next_ = 0;
  Pose X_WC_start_arm_;
  Pose X_WC_start_command_;
  double start_time_ = 0;
  MonitorSample sample_;           // this cycle's
  Vector6 moved_C_ = Vector6::Zero();
  Vector6 peak_ = Vector6::Zero();
};

/// A joint-interpolated move (VAL II's MOVE) to joint angles in rad.
class JointMove : public Motion {
 public:
  explicit JointMove(const JointVector& q_target);
  bool runs_with_gripper_open(const ValController& controller) const override;  // joint 6 alone
  void start(ValController& controller) override;
  MotionResult cycle(ValController& controller, bool abort_requested) override;
  void complete(const ValController& controller, Completion& completion) const override;

 private:
  JointVector q_target_;
  JointVector q_start_;
  Pose X_WT_start_command_;
  std::int64_t cycles_total_ = 1;
  std::int64_t cycles_done_ = 0;
  double start_time_ = 0;
};

/// Holds the arm still for a while (VAL II's DELAY): the set-point does not move; ends early only on an abort.
class Dwell : public Motion {
 public:
  explicit Dwell(double seconds) : seconds_(seconds) {}
  bool runs_while_stopped() const override { return true; }  // it holds the arm (zero-sensor! settles with one)
  bool runs_with_gripper_open(const ValController&) const override { return true; }
  void start(ValController& controller) override;
  MotionResult cycle(ValController& controller, bool abort_requested) override;
  void complete(const ValController& controller, Completion& completion) const override;

 private:
  double seconds_;
  double start_time_ = 0;
  std::int64_t cycles_ = 0;
};

/// Backs the tool out of a sensor-range stop (the recovery (clear-protective-stop! MM) runs): a straight line
/// along the force that tripped the latched stop (the environment's push on the peg, so away from what the peg
/// presses on; the sample at its start when none is latched, so a tare since changes nothing), at `speed`
/// m/s, until the sensor reads within its range (reached) or `distance` m is covered (a sensor-range stop again).
/// It runs while the stop is latched; it holds orientation.
class BackOff : public Motion {
 public:
  BackOff(double distance, double speed) : distance_(distance), speed_(speed) {}
  bool runs_while_stopped() const override { return true; }
  void start(ValController& controller) override;
  MotionResult cycle(ValController& controller, bool abort_requested) override;
  void accepted(ValController& controller) override;
  void complete(const ValController& controller, Completion& completion) const override;

 private:
  double distance_;
  double speed_;
  double start_time_ = 0;
  std::int64_t cycles_ = 0;
  double travelled_ = 0;
  Eigen::Vector3d direction_T_ = Eigen::Vector3d::Zero();
  MonitorSample sample_;
  Vector6 pending_ = Vector6::Zero();  // this cycle's increment, until the controller sends it
  Vector6 moved_T_ = Vector6::Zero();
  Vector6 peak_ = Vector6::Zero();
};

/// Quintic time scaling on [0, 1]: zero velocity and acceleration at both ends; peak rate 1.875.
double smooth_profile(double s);

}  // namespace armmon::daemon
