// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/val_controller.h"
#include "daemon/control/units.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "daemon/control/monitor_sample.h"
#include "sim/puma_kinematics.h"
#include "sim/spatial.h"

namespace armmon::daemon {
namespace {

constexpr const char* kAxisNames[6] = {"x", "y", "z", "rx", "ry", "rz"};

// The sentence of a protective stop whose cause says it all (the law's own stops and the controller's checks).
std::string protective_detail(ProtectiveCause cause, int axis) {
  std::ostringstream out;
  switch (cause) {
    case ProtectiveCause::sensor_range: out << "a force or torque beyond the sensor's range"; break;
    case ProtectiveCause::deviation: out << "the commanded offset left the deviation limit on " << kAxisNames[std::max(axis, 0)]; break;
    case ProtectiveCause::non_finite: out << "a non-finite number in the loop"; break;
    case ProtectiveCause::singularity: out << "the arm is at a singular configuration"; break;
    case ProtectiveCause::sensor_dropout:
      out << "no new sample from the wrist sensor for longer than its delay and " << SensorWatch::kStalePeriods
          << " periods";
      break;
    case ProtectiveCause::sensor_stuck:
      out << SensorWatch::kStuckSamples << " samples from the wrist sensor in a row identical bit for bit";
      break;
    case ProtectiveCause::sensor_spike:
      out << "a step between two samples of the wrist sensor beyond half its range";
      break;
    case ProtectiveCause::sensor_nan: out << "the wrist sensor sent a non-finite number"; break;
    case ProtectiveCause::cycle_overrun: out << "a controller cycle overran its period"; break;
    case ProtectiveCause::sandbox_lost: out << "the sandbox process of the client running the motion died"; break;
    default: out << to_string(cause); break;
  }
  return out.str();
}

}  // namespace

ValController::ValController(sim::Cell& cell, const TimingSettings& timing, const ControllerSettings& settings,
                             sim::ArmConfiguration configuration)
    : cell_(cell), settings_(settings), start_settings_(settings), configuration_(configuration) {
  const double dt = cell.physics_step();
  period_steps_ = std::max<std::int64_t>(1, std::llround(timing.alter_period / dt));
  period_ = static_cast<double>(period_steps_) * dt;
  // Exactly 1 at VAL II's own period, so the paper's guard (and its traces) stay bit for bit.
  const double scale = period_ / settings.alter_step_limit_period;
  step_limit_scale_ = std::abs(scale - 1) < 1e-9 ? 1.0 : scale;
  phase_steps_ = timing.random_alter_phase
                     ? static_cast<std::int64_t>(cell.rng().uniform(0.0, static_cast<double>(period_steps_)))
                     : 0;
  {
    // Its own sub-stream of the seed (draws only on the seed, not on what the cell drew before).
    constexpr std::uint64_t kControllerClockStream = 0x63636c6f636b;  // "cclock"
    sim::Rng clock = cell.rng().derive(kControllerClockStream);
    const double bound = timing.controller_clock.rate_error_bound_ppm * 1e-6;
    const double rate = clock.uniform(-1.0, 1.0);
    clock_rate_error_ = bound > 0 ? rate * bound : 0.0;
    clock_ = sim::TickClock(period_, phase(), clock_rate_error_, timing.controller_clock, sim::Rng(clock.next_u64()));
  }
  q_command_ = cell.arm().joint_positions();
  q_next_ = q_command_;
  q_servo_ = q_command_;
  q_interpolated_ = q_command_;
  cycle_start_step_ = cell.steps();
  watch_.reset(cell.sensor().settings(), cell.time());
  overrun_limit_ = std::max(kOverrunMargin * period_, dt) + sim::WristSensor::kTimeTolerance;
}

Pose ValController::X_WT_command() const {
  return cell_.arm().settings().X_W0 * sim::puma_fk(q_command_) * cell_.X_FT();
}

sim::IkResult ValController::solve_tool_ik(const Pose& X_WT, const JointVector& q_near) const {
  const Pose X_0F = cell_.arm().settings().X_W0.inverse() * X_WT * cell_.X_FT().inverse();
  return sim::puma_ik_near(X_0F, configuration_, q_near);
}

std::string describe_joint_limit(int joint, const std::string& what) {
  const auto& dh = sim::puma560_dh()[static_cast<std::size_t>(joint)];
  std::ostringstream out;
  out << "joint " << joint + 1 << ' ' << what << " beyond its limits " << to_deg(dh.q_min) << ".."
      << to_deg(dh.q_max) << " deg";
  return out.str();
}

std::string ValController::describe_ik_failure(const sim::IkResult& result) const {
  if (result.status == sim::IkStatus::unreachable) {
    return "the pose is out of the arm's reach in configuration " + sim::configuration_name(configuration_);
  }
  std::ostringstream at;
  at << "would be at " << to_deg(result.q[result.joint]) << " deg,";
  return describe_joint_limit(result.joint, at.str());
}

ProtectiveCause ValController::check_joints(const JointVector& q, int* joint) const {
  if (!q.allFinite()) return ProtectiveCause::non_finite;
  if (!sim::within_limits(q, joint)) return ProtectiveCause::joint_limit;
  if (sim::manipulability(q) < settings_.min_manipulability) return ProtectiveCause::singularity;
  return ProtectiveCause::none;
}

ProtectiveCause ValController::check_step(const JointVector& q_from, const JointVector& q_to, int* joint) const {
  for (int i = 0; i < 6; ++i) {
    if (std::abs(q_to[i] - q_from[i]) > M_PI) {
      if (joint) *joint = i;
      return ProtectiveCause::joint_limit;
    }
  }
  return check_joints(q_to, joint);
}

ProtectiveCause ValController::check_set_point(const JointVector& q_from, const JointVector& q_to, int* joint) const {
  if (!q_to.allFinite()) return ProtectiveCause::non_finite;
  for (int i = 0; i < 6; ++i) {
    if (std::abs(q_to[i] - q_from[i]) > M_PI) {
      if (joint) *joint = i;
      return ProtectiveCause::joint_limit;
    }
  }
  if (!sim::within_limits(q_to, joint)) return ProtectiveCause::joint_limit;
  return ProtectiveCause::none;
}

namespace {

// What a motion becomes while a protective stop is latched: it ends at its first cycle with the latched cause,
// having moved nothing, and says what is latched and what clears it.
class LatchedRefusal : public Motion {
 public:
  explicit LatchedRefusal(const LatchedStop& latched)
      : cause_(latched.cause), axis_(latched.axis) {
    std::ostringstream text;
    text << "refused: a protective stop (" << to_string(latched.cause) << ", at " << latched.time
         << " s: " << latched.detail << ") is latched; " << how_to_clear(latched.cause);
    detail_ = text.str();
  }
  void start(ValController& controller) override { start_time_ = controller.time(); }
  MotionResult cycle(ValController& controller, bool abort_requested) override {
    (void)controller;
    if (abort_requested) return MotionResult::finished(Outcome::abort);
    return MotionResult::finished(Outcome::protective_stop, axis_, cause_, detail_.c_str());
  }
  void complete(const ValController& controller, Completion& c) const override {
    c.elapsed = controller.time() - start_time_;
    c.end_time = controller.time();
  }

 private:
  ProtectiveCause cause_;
  int axis_;
  std::string detail_;
  double start_time_ = 0;
};

}  // namespace

std::string ValController::clear_protective_stop() {
  if (motion_) return "a motion is running";
  if (latched_.cause == ProtectiveCause::none) return "";
  const MonitorSample sample = read_sample_in_C(cell_, Pose::Identity(), time());
  std::ostringstream why;
  if (latched_.cause == ProtectiveCause::sensor_range && sample.saturated) {
    why << "the sensor still reads beyond its range (|f| " << sample.wrench_C.head<3>().norm()
        << " N): the tool still presses on something; " << how_to_clear(latched_.cause);
    return why.str();
  }
  if (latched_.cause == ProtectiveCause::non_finite && !sample.wrench_C.allFinite()) {
    return "the sensor still reads a non-finite number";
  }
  if (watch_.still_holds(latched_.cause)) {
    why << "the fault is still there (" << to_string(latched_.cause) << "): " << how_to_clear(latched_.cause);
    return why.str();
  }
  // The other causes were a step the controller refused: the arm holds the last step it accepted, so they are gone.
  latched_ = LatchedStop{};
  return "";
}

void ValController::start(std::unique_ptr<Motion> motion) {
  if (latched_.cause != ProtectiveCause::none && !motion->runs_while_stopped()) {
    motion = std::make_unique<LatchedRefusal>(latched_);
  }
  if (cell_.gripper_open() && !motion->runs_with_gripper_open(*this)) {
    throw MotionError("gripper-open",
                      "the gripper is open: the arm may only hold still or turn joint 6 alone (move-joints) until "
                      "(gripper-close!)");
  }
  const Pose X_WT_nominal = X_WT_command();
  motion->start(*this);
  X_WT_nominal_ = X_WT_nominal;  // the ALTER port starts afresh with each motion
  alter_T_.setZero();
  motion_ = std::move(motion);
  motion_started_ = true;
  report_.in_motion = true;
}

bool ValController::before_physics_step(bool abort_requested, ProtectiveCause external) {
  const std::int64_t step = cell_.steps();
  watch_.observe(cell_.sensor(), cell_.time());
  const bool cycle_due = cell_.time() >= clock_.next() - sim::WristSensor::kTimeTolerance &&
                         cell_.time() >= stall_until_ - sim::WristSensor::kTimeTolerance;
  if (cycle_due) {
    const double lateness = cell_.time() - clock_.next();  // against this cycle's tick
    clock_.advance();
    while (clock_.next() <= cell_.time() + sim::WristSensor::kTimeTolerance) clock_.advance();  // never two at once
    // The previous cycle's set-point has been reached by the interpolation, unless the cycle came early (its
    // clock's jitter): then it starts from where the interpolation got to and drops the rest of that segment (the
    // next set-point is taken from the motion's own reference, so nothing is lost), so the set-point never jumps.
    if (step - cycle_start_step_ < period_steps_) q_next_ = q_interpolated_;
    q_command_ = q_next_;
    cycle_start_step_ = step;
    ++cycle_;
    report_.time = cell_.time();
    report_.cycle = cycle_;
    if (motion_) {
      // The cell's faults, at the first cycle after their detection; an abort is the client's own stop.
      const bool moves = latched_.cause == ProtectiveCause::none && !motion_->runs_while_stopped();
      if (abort_requested) {
        run_motion_cycle(true);
      } else if (external != ProtectiveCause::none) {
        finish(Stop{Outcome::protective_stop, -1, external}, protective_detail(external, -1), cell_.time());
      } else if (lateness > overrun_limit_ && latched_.cause == ProtectiveCause::none) {
        finish(Stop{Outcome::protective_stop, -1, ProtectiveCause::cycle_overrun},
               protective_detail(ProtectiveCause::cycle_overrun, -1), cell_.time());
      } else if (moves && watch_.flagged() != ProtectiveCause::none) {
        finish(Stop{Outcome::protective_stop, -1, watch_.flagged()}, protective_detail(watch_.flagged(), -1),
               watch_.flagged_at());
      } else {
        run_motion_cycle(false);
      }
    } else {
      q_next_ = q_command_;
    }
    watch_.clear_flag();  // a flag is for the next cycle's motion; a condition that lasts flags itself again
    if (overrun_at_ >= 0 && cell_.time() >= overrun_at_ - sim::WristSensor::kTimeTolerance) {
      stall_until_ = cell_.time() + 2.5 * period_;  // this cycle "takes" 2.5 periods: the next tick is missed
      overrun_at_ = -1;
    }
  }
  // The servo interpolates the cycle's set-point linearly, as VAL II's servo did between trajectory points.
  const double s = static_cast<double>(step + 1 - cycle_start_step_) / static_cast<double>(period_steps_);
  const JointVector q_target = q_command_ + (q_next_ - q_command_) * std::min(1.0, s);
  q_interpolated_ = q_target;
  const double dt = cell_.physics_step();
  const JointVector q_previous = q_servo_;
  if (cell_.arm_model() == sim::ArmModel::servo) {
    // The servo arm's joint servos follow it with their own dynamics (sim/puma_arm.h): no filter here.
    q_servo_ = q_target;
  } else {
    const double follow = settings_.servo_time_constant > 0 ? 1.0 - std::exp(-dt / settings_.servo_time_constant) : 1.0;
    q_servo_ += follow * (q_target - q_servo_);
  }
  cell_.arm().set_servo_target(q_servo_, (q_servo_ - q_previous) / dt, dt);
  return cycle_due;
}

void ValController::run_motion_cycle(bool abort_requested) {
  const MotionResult result = motion_->cycle(*this, abort_requested);
  switch (result.kind) {
    case MotionResult::Kind::alter:
      return apply_alter(result);
    case MotionResult::Kind::set_point: {
      int joint = -1;
      const ProtectiveCause cause = check_set_point(q_command_, result.q, &joint);
      if (cause == ProtectiveCause::none) {
        q_next_ = result.q;
        return;
      }
      return finish(Stop{Outcome::protective_stop, -1, cause},
                    cause == ProtectiveCause::joint_limit ? describe_joint_limit(joint, "would turn")
                                                          : protective_detail(cause, -1));
    }
    case MotionResult::Kind::finished:
      return finish(result.stop, result.stop.outcome == Outcome::protective_stop && !result.stop.detail
                                     ? protective_detail(result.stop.cause, result.stop.axis)
                                     : std::string());
  }
}

void ValController::apply_alter(const MotionResult& request) {
  // Cumulative offsets add up (dashpot), the others replace (spring); the step limit sees the change either way.
  const Vector6 change_T = request.cumulative ? request.alter_T : Vector6(request.alter_T - alter_T_);
  const Vector6 alter_T = request.cumulative ? Vector6(alter_T_ + request.alter_T) : request.alter_T;
  const Vector6 limit = alter_step_limit();
  ProtectiveCause cause = ProtectiveCause::none;
  int axis = -1;
  for (int i = 0; i < 6 && cause == ProtectiveCause::none; ++i) {
    if (std::abs(change_T[i]) > limit[i]) {
      cause = ProtectiveCause::offset_limit;
      axis = i;
    }
  }
  sim::IkResult ik;
  if (cause == ProtectiveCause::none) {
    const Pose X_WT = X_WT_nominal_ * sim::pose_from_offset(alter_T);
    ik = solve_tool_ik(X_WT, q_command_);
    if (ik.status == sim::IkStatus::unreachable) cause = ProtectiveCause::unreachable;
    else if (ik.status == sim::IkStatus::joint_limit) cause = ProtectiveCause::joint_limit;
    else cause = check_step(q_command_, ik.q, &axis);
  }
  if (cause == ProtectiveCause::none) {
    q_next_ = ik.q;
    alter_T_ = alter_T;
    motion_->accepted(*this);
    return;
  }
  std::string detail;
  if (cause == ProtectiveCause::offset_limit) {
    detail = std::string("the ALTER port refused an offset step beyond its limit on ") + kAxisNames[axis];
  } else if (cause == ProtectiveCause::unreachable || ik.status == sim::IkStatus::joint_limit) {
    detail = describe_ik_failure(ik);
  } else if (cause == ProtectiveCause::joint_limit) {
    detail = describe_joint_limit(axis, "would turn");
  } else {
    detail = protective_detail(cause, axis);
  }
  // An axis names the offset's axis; a joint's index goes into the detail.
  finish(Stop{Outcome::protective_stop, cause == ProtectiveCause::offset_limit ? axis : -1, cause}, std::move(detail));
}

void ValController::finish(const Stop& stop, std::string detail, double detected_at) {
  // What the motion commanded before this cycle still runs; after that the arm holds.
  last_completion_ = Completion{};
  motion_->complete(*this, last_completion_);
  last_completion_.detected_at = detected_at;
  last_completion_.outcome = stop.outcome;
  last_completion_.axis = stop.axis;
  last_completion_.cause = stop.cause;
  last_completion_.detail = stop.detail ? std::string(stop.detail) : std::move(detail);
  // A protective stop latches until it is cleared (clear_protective_stop); a refused motion keeps the first one.
  if (stop.outcome == Outcome::protective_stop && latched_.cause == ProtectiveCause::none) {
    latched_ = LatchedStop{stop.cause, stop.axis, last_completion_.detail, time(),
                           read_sample_in_C(cell_, Pose::Identity(), time()).wrench_C};
  }
  motion_.reset();
  report_.in_motion = false;
}

void ValController::restore_start_speeds() {
  settings_.linear_speed = start_settings_.linear_speed;
  settings_.angular_speed = start_settings_.angular_speed;
  settings_.joint_speed = start_settings_.joint_speed;
}

}  // namespace armmon::daemon
