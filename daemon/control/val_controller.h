// SPDX-License-Identifier: Apache-2.0
// The VAL II controller as the arm monitor saw it: a trajectory cycle every 28 ms (joint-interpolated MOVE,
// straight-line MOVES, relative tool moves, ALTER mode), the joint set-point interpolated by the servo over each
// cycle, and the PUMA's inverse kinematics. Runs on the control thread only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "daemon/control/completion.h"
#include "daemon/control/motion.h"
#include "daemon/control/sensor_watch.h"
#include "daemon/control/stop_cause.h"
#include "daemon/control/timing.h"
#include "daemon/control/units.h"
#include "sim/cell.h"

namespace armmon::daemon {

struct ControllerSettings {
  double linear_speed = 0.050;              ///< m/s, MOVES and relative moves (VAL II's SPEED)
  double angular_speed = from_deg(30);   ///< rad/s of the tool's orientation in MOVES
  double joint_speed = from_deg(30);        ///< rad/s of the fastest joint in MOVE
  /// The ALTER port refuses a cycle's offset beyond this, m and rad, in the tool frame (VAL II's own guard), given
  /// for a cycle of alter_step_limit_period. The port scales it to its own period, so the guard is a speed
  /// (71 mm/s, 41 deg/s) whatever the period: 2 mm per 28 ms cycle, 71 um per 1 ms cycle.
  Vector6 alter_step_limit = (Vector6() << 0.002, 0.002, 0.002, 0.02, 0.02, 0.02).finished();
  double alter_step_limit_period = 0.028;   ///< s: VAL II's cycle, for which alter_step_limit is given
  /// The rigid arm's joint servo follows its set-point as a first-order lag with this time constant (s): the PUMA's
  /// servo bandwidth, and what keeps a fast force loop off the payload's resonance (design §4a). 0: no lag. The
  /// servo arm (sim::ArmModel::servo) has its servo's own lag instead and ignores it.
  double servo_time_constant = 0.005;
  /// Below this manipulability (|det J|, m³) the arm is taken to be at a singularity. The start pose has 0.066;
  /// 0.005 is about 4 degrees of joint 5 from the wrist singularity there.
  double min_manipulability = 0.005;
};

/// What the last controller cycle saw and decided, for traces and status. SI; C is the active compliance frame.
struct CycleReport {
  double time = 0;                            ///< s
  std::int64_t cycle = 0;                     ///< controller cycle index since the start
  Vector6 sample_C = Vector6::Zero();         ///< N, N·m: the sensor sample the monitor used, in C
  double sample_age = -1;                     ///< s since that sample was measured (-1: none)
  Vector6 moved_C = Vector6::Zero();          ///< m, rad: commanded offset of the active command, in C
  bool in_motion = false;
};

class ValController;

/// A protective stop the controller holds (latches) until it is cleared, as on a real controller: until then it
/// refuses every motion that would move the arm.
struct LatchedStop {
  ProtectiveCause cause = ProtectiveCause::none;
  int axis = -1;
  std::string detail;  ///< the stopped motion's sentence
  double time = 0;     ///< s: when it tripped
  Vector6 wrench_T = Vector6::Zero();  ///< N, N·m: the sensor's sample then, in the tool frame (as tared then)
};

/// "joint J ... its limits LO..HI deg": the one wording of a joint-limit error; `what` says what is beyond them,
/// e.g. "would be at 231 deg," (J is 0-based here, 1-based in the text).
std::string describe_joint_limit(int joint, const std::string& what);

class ValController {
 public:
  ValController(sim::Cell& cell, const TimingSettings& timing, const ControllerSettings& settings,
                sim::ArmConfiguration configuration);

  /// Every physics step, before the cell steps: runs a controller cycle when one is due, then sets the servo's
  /// interpolated set-point. Returns true when a cycle ran. Allocation-free while a motion runs. At a cycle the
  /// motion says what it wants and the controller checks it before anything is sent: an ALTER offset against the
  /// port's step limit (alter_step_limit), the inverse kinematics and check_step; a set-point with
  /// check_set_point. A refusal ends the motion with a protective stop, worded here for every motion.
  /// The cell's faults (docs/faults.md) end it too, at the cycle after their detection: `external` (a stop asked
  /// from outside the controller: sandbox-lost, the real-time pace's cycle-overrun; none otherwise), a cycle
  /// that starts more than kOverrunMargin of its period late (cycle-overrun), and the sensor watch's flags
  /// (sensor-*, for a motion that moves the arm while nothing is latched).
  bool before_physics_step(bool abort_requested, ProtectiveCause external = ProtectiveCause::none);
  /// A cycle later than this fraction of the period past its tick (and at least a physics step) is an overrun.
  static constexpr double kOverrunMargin = 0.25;
  /// For tests (docs/faults.md): the first cycle at or after `at` (s) takes 2.5 periods, so the next tick is
  /// missed and the cycle after it starts late.
  void inject_overrun(double at) noexcept { overrun_at_ = at; }
  /// The monitor's watch over the sensor's samples (its rules: sensor_watch.h).
  const SensorWatch& sensor_watch() const { return watch_; }
  /// Starts a motion at the next cycle; start() runs now and may throw MotionError (then nothing changes). While a
  /// protective stop is latched a motion that does not run_while_stopped() is refused: it ends at its first cycle
  /// with the latched stop's cause, having moved nothing.
  void start(std::unique_ptr<Motion> motion);
  /// The latched protective stop (cause none: none is latched).
  const LatchedStop& latched_stop() const { return latched_; }
  /// Clears the latched stop once its cause is gone; returns "" when cleared (or none was latched), else why not.
  /// Not while a motion runs.
  std::string clear_protective_stop();
  bool busy() const { return motion_ != nullptr; }
  /// The running motion, or nullptr.
  const Motion* motion() const { return motion_.get(); }
  /// The finished motion's completion; valid after busy() turned false, until the next start().
  const Completion& last_completion() const { return last_completion_; }

  // --- for motions ---
  sim::Cell& cell() { return cell_; }
  const sim::Cell& cell() const { return cell_; }
  const ControllerSettings& settings() const { return settings_; }
  ControllerSettings& settings() { return settings_; }
  /// VAL II's SPEED back to what the controller started with: a new controlling client must not inherit the last
  /// one's crawl.
  void restore_start_speeds();
  double period() const { return period_; }
  /// The ALTER port's step guard for this controller's period, m and rad per cycle (see alter_step_limit).
  Vector6 alter_step_limit() const { return settings_.alter_step_limit * step_limit_scale_; }
  /// s: when the first cycle falls (the cycles run at phase + k * period).
  double phase() const { return static_cast<double>(phase_steps_) * cell_.physics_step(); }
  /// The controller clock's rate error this trial (dimensionless; drawn within the timing's bound).
  double clock_rate_error() const { return clock_rate_error_; }
  double time() const { return cell_.time(); }
  std::int64_t cycle_index() const { return cycle_; }
  const JointVector& q_command() const { return q_command_; }
  /// Where the controller is sending the tool: FK of the commanded joints and the rigid tool.
  Pose X_WT_command() const;
  /// The ALTER port's offset so far, m and rad in T, from X_WT_nominal() (zero when the motion started).
  const Vector6& alter_offset_T() const { return alter_T_; }
  /// Where the running motion started the tool (FK of the set-point then): what ALTER offsets are taken from.
  const Pose& X_WT_nominal() const { return X_WT_nominal_; }
  /// Inverse kinematics of a tool pose in W in the controller's configuration, nearest q_near.
  sim::IkResult solve_tool_ik(const Pose& X_WT, const JointVector& q_near) const;
  /// A sentence on why the IK failed, for completions and errors.
  std::string describe_ik_failure(const sim::IkResult& result) const;
  /// Checks joint limits and the singularity margin of q; returns the protective cause or none.
  ProtectiveCause check_joints(const JointVector& q, int* joint) const;
  /// Checks a step from q_from to q_to: a joint that would turn by more than pi in one step has had its IK solution
  /// wrapped by 2 pi to stay within its limits, so the continuous motion is beyond the limit (joint_limit).
  ProtectiveCause check_step(const JointVector& q_from, const JointVector& q_to, int* joint) const;
  /// Checks a joint set-point of VAL II's own motions: finite, no turn beyond pi in one step, within the joint
  /// limits (a MOVE may pass near a singularity: joint interpolation does not need the Jacobian).
  ProtectiveCause check_set_point(const JointVector& q_from, const JointVector& q_to, int* joint) const;
  sim::ArmConfiguration configuration() const { return configuration_; }
  CycleReport& report() { return report_; }
  const CycleReport& report() const { return report_; }

 private:
  void run_motion_cycle(bool abort_requested);
  /// The ALTER port: the step limit, the IK and check_step; sends the offset or ends the motion.
  void apply_alter(const MotionResult& request);
  /// Ends the running motion with stop; detail (when stop.detail is null) is the controller's sentence.
  void finish(const Stop& stop, std::string detail, double detected_at = -1);

  sim::Cell& cell_;
  ControllerSettings settings_;
  const ControllerSettings start_settings_;
  sim::ArmConfiguration configuration_;
  double period_;
  double step_limit_scale_ = 1;  // period_ / settings_.alter_step_limit_period
  std::int64_t period_steps_;
  std::int64_t phase_steps_;
  // The controller's own clock (sim/sensor_clock.h): a cycle runs at the first physics step at or after its tick.
  sim::TickClock clock_;
  double clock_rate_error_ = 0;
  std::int64_t cycle_ = 0;
  JointVector q_command_;   // set-point reached at the end of the previous cycle
  JointVector q_next_;      // set-point for the end of this cycle
  JointVector q_servo_;     // the servo's lagged set-point, sent to the joint motors
  JointVector q_interpolated_ = JointVector::Zero();  // the interpolated set-point of the last step
  Pose X_WT_nominal_ = Pose::Identity();  // the ALTER port's reference: the tool's commanded pose at the start
  Vector6 alter_T_ = Vector6::Zero();     // the ALTER port's offset so far, in T
  std::int64_t cycle_start_step_ = 0;
  std::unique_ptr<Motion> motion_;
  bool motion_started_ = false;
  Completion last_completion_;
  LatchedStop latched_;
  CycleReport report_;
  SensorWatch watch_;
  double overrun_limit_ = 0;            // s: a cycle later than this past its tick is an overrun
  double overrun_at_ = -1;              // s: the injected overrun's time (-1: none)
  double stall_until_ = 0;              // s: no cycle before this (an injected overrun)
};

}  // namespace armmon::daemon
