// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/val_motions.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "daemon/control/units.h"
#include "sim/puma_kinematics.h"
#include "sim/spatial.h"

namespace armmon::daemon {

double smooth_profile(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 + s * (-15 + 6 * s));
}

// ---------------------------------------------------------------- MOVES and guarded moves

StraightMove::StraightMove(const Pose& X_WT_target, const Vector6& thresholds_C, const Pose& X_TC, double timeout)
    : X_WT_target_(X_WT_target), thresholds_C_(thresholds_C), X_TC_(X_TC), timeout_(timeout) {}

void StraightMove::start(ValController& controller) {
  const Pose X_WT_start = controller.X_WT_command();
  const double distance = (X_WT_target_.translation() - X_WT_start.translation()).norm();
  const Eigen::Quaterniond q_start(X_WT_start.rotation()), q_end(X_WT_target_.rotation());
  const double angle = q_start.angularDistance(q_end);
  const auto& settings = controller.settings();
  const double duration = 1.875 * std::max(distance / settings.linear_speed, angle / settings.angular_speed);
  const auto cycles = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(duration / controller.period())));
  // The target itself first, so a pose out of reach is named as such rather than by where the line fails.
  const sim::IkResult at_target = controller.solve_tool_ik(X_WT_target_, controller.q_command());
  if (at_target.status == sim::IkStatus::unreachable) {
    throw MotionError("unreachable", "the target is out of the arm's reach: " + controller.describe_ik_failure(at_target));
  }
  path_.clear();
  path_.reserve(static_cast<std::size_t>(cycles));
  JointVector q = controller.q_command();
  for (std::int64_t k = 1; k <= cycles; ++k) {
    const double s = smooth_profile(static_cast<double>(k) / static_cast<double>(cycles));
    Pose X(q_start.slerp(s, q_end));
    X.translation() = X_WT_start.translation() + s * (X_WT_target_.translation() - X_WT_start.translation());
    const sim::IkResult ik = controller.solve_tool_ik(X, q);
    if (ik.status != sim::IkStatus::ok) {
      throw MotionError(ik.status == sim::IkStatus::unreachable ? "unreachable" : "joint-limit",
                        "the straight line to the target leaves the workspace: " + controller.describe_ik_failure(ik));
    }
    int joint = -1;
    const ProtectiveCause cause = controller.check_step(q, ik.q, &joint);
    if (cause == ProtectiveCause::singularity) {
      throw MotionError("singularity", "the straight line to the target passes through a singular configuration");
    }
    if (cause == ProtectiveCause::joint_limit) {
      throw MotionError("joint-limit", "the straight line to the target: " + describe_joint_limit(joint, "would turn"));
    }
    q = ik.q;
    path_.push_back(q);
  }
  next_ = 0;
  X_WC_start_arm_ = controller.cell().X_WT_arm() * X_TC_;
  X_WC_start_command_ = X_WT_start * X_TC_;
  start_time_ = controller.time();
}

MotionResult StraightMove::cycle(ValController& controller, bool abort_requested) {
  sample_ = read_sample_in_C(controller.cell(), X_TC_, controller.time());
  CycleReport& report = controller.report();
  report_sample(report, sample_, controller.time());
  moved_C_ = sim::offset_from_pose(X_WC_start_command_.inverse() * controller.X_WT_command() * X_TC_);
  report.moved_C = moved_C_;
  if (sample_.valid && sample_.wrench_C.allFinite()) peak_ = peak_.cwiseMax(sample_.wrench_C.cwiseAbs());
  if (abort_requested) return MotionResult::finished(Outcome::abort);
  if (!sample_.wrench_C.allFinite()) {
    return MotionResult::finished(Outcome::protective_stop, -1, ProtectiveCause::non_finite, "a non-finite sensor sample");
  }
  if (sample_.saturated) {
    return MotionResult::finished(Outcome::protective_stop, -1, ProtectiveCause::sensor_range,
                                  "a force or torque beyond the sensor's range");
  }
  for (int i = 0; i < 6; ++i) {
    if (thresholds_C_[i] > 0 && std::abs(sample_.wrench_C[i]) > thresholds_C_[i]) return MotionResult::finished(Outcome::force, i);
  }
  if (timeout_ > 0 && controller.time() - start_time_ >= timeout_) return MotionResult::finished(Outcome::timeout);
  if (next_ >= path_.size()) return MotionResult::finished(Outcome::reached);
  return MotionResult::set_point(path_[next_++]);
}

void StraightMove::complete(const ValController& controller, Completion& c) const {
  c.wrench_C = sample_.wrench_C;
  c.sample_time = sample_.valid ? sample_.measured_at : -1;
  c.elapsed = controller.time() - start_time_;
  c.end_time = controller.time();
  c.moved_C = moved_C_;
  c.displacement_C = sim::offset_from_pose(X_WC_start_arm_.inverse() * (controller.cell().X_WT_arm() * X_TC_));
  c.cycles = static_cast<std::int64_t>(next_);
  c.peak_wrench_C = peak_;
}

// ---------------------------------------------------------------- DELAY

void Dwell::start(ValController& controller) {
  if (!(seconds_ >= 0) || !std::isfinite(seconds_)) throw MotionError("wrong-type-arg", "a dwell needs a finite time >= 0 s");
  start_time_ = controller.time();
  cycles_ = 0;
}

MotionResult Dwell::cycle(ValController& controller, bool abort_requested) {
  // The sample in T, for the report: a dwell commands no offset.
  CycleReport& report = controller.report();
  report_sample(report, read_sample_in_C(controller.cell(), Pose::Identity(), controller.time()), controller.time());
  report.moved_C.setZero();
  const double elapsed = controller.time() - start_time_;
  if (abort_requested) return MotionResult::finished(Outcome::abort);
  if (elapsed >= seconds_ - 1e-9) return MotionResult::finished(Outcome::reached);
  ++cycles_;
  return MotionResult::set_point(controller.q_command());
}

void Dwell::complete(const ValController& controller, Completion& c) const {
  c.cycles = cycles_;
  c.elapsed = controller.time() - start_time_;
  c.end_time = controller.time();
}

// ---------------------------------------------------------------- backing out of a sensor-range stop

void BackOff::start(ValController& controller) {
  if (!(distance_ > 0) || !std::isfinite(distance_) || !(speed_ > 0) || !std::isfinite(speed_)) {
    throw MotionError("wrong-type-arg", "backing off needs a finite distance and speed > 0");
  }
  const LatchedStop& latched = controller.latched_stop();
  const Eigen::Vector3d force = latched.cause == ProtectiveCause::sensor_range
                                    ? Eigen::Vector3d(latched.wrench_T.head<3>())
                                    : Eigen::Vector3d(read_sample_in_C(controller.cell(), Pose::Identity(),
                                                                       controller.time()).wrench_C.head<3>());
  direction_T_ = force.allFinite() && force.norm() > 0 ? Eigen::Vector3d(force.normalized()) : Eigen::Vector3d::Zero();
  start_time_ = controller.time();
}

MotionResult BackOff::cycle(ValController& controller, bool abort_requested) {
  sample_ = read_sample_in_C(controller.cell(), Pose::Identity(), controller.time());
  CycleReport& report = controller.report();
  report_sample(report, sample_, controller.time());
  report.moved_C = moved_T_;
  if (sample_.valid && sample_.wrench_C.allFinite()) peak_ = peak_.cwiseMax(sample_.wrench_C.cwiseAbs());
  if (abort_requested) return MotionResult::finished(Outcome::abort);
  if (!sample_.valid || !sample_.wrench_C.allFinite()) {
    return MotionResult::finished(Outcome::protective_stop, -1, ProtectiveCause::non_finite, "a non-finite sensor sample");
  }
  if (!sample_.saturated) return MotionResult::finished(Outcome::reached);
  if (travelled_ >= distance_ - 1e-12 || direction_T_.norm() == 0) {
    return MotionResult::finished(Outcome::protective_stop, -1, ProtectiveCause::sensor_range,
                                  "the sensor still reads beyond its range after backing off as far as asked");
  }
  const double step = std::min(speed_ * controller.period(), distance_ - travelled_);
  Vector6 increment = Vector6::Zero();
  increment.head<3>() = direction_T_ * step;
  ++cycles_;
  pending_ = increment;
  return MotionResult::alter(increment, true);
}

void BackOff::accepted(ValController& controller) {
  (void)controller;
  moved_T_ += pending_;
  travelled_ += pending_.head<3>().norm();
}

void BackOff::complete(const ValController& controller, Completion& c) const {
  (void)controller;
  c.wrench_C = sample_.wrench_C;
  c.sample_time = sample_.valid ? sample_.measured_at : -1;
  c.peak_wrench_C = peak_;
  c.moved_C = moved_T_;
  c.displacement_C = moved_T_;
  c.cycles = cycles_;
  c.elapsed = controller.time() - start_time_;
  c.end_time = controller.time();
}

// ---------------------------------------------------------------- MOVE

JointMove::JointMove(const JointVector& q_target) : q_target_(q_target) {}

bool JointMove::runs_with_gripper_open(const ValController& controller) const {
  // Joints 1 to 5 where they are (a target made from the encoders' reading, within 0.05 degrees of the command):
  // only the wrist's last joint turns, about the tool's axis, the peg's; start() holds the others as commanded.
  constexpr double kSame = 0.05 * M_PI / 180;  // rad
  return ((q_target_ - controller.q_command()).head<5>().cwiseAbs().maxCoeff() <= kSame);
}

void JointMove::start(ValController& controller) {
  if (controller.cell().gripper_open()) q_target_.head<5>() = controller.q_command().head<5>();
  int joint = -1;
  if (!sim::within_limits(q_target_, &joint)) {
    std::ostringstream target;
    target << "target " << to_deg(q_target_[joint]) << " deg is";
    throw MotionError("joint-limit", describe_joint_limit(joint, target.str()));
  }
  q_start_ = controller.q_command();
  X_WT_start_command_ = controller.X_WT_command();
  const double largest = (q_target_ - q_start_).cwiseAbs().maxCoeff();
  const double duration = 1.875 * largest / controller.settings().joint_speed;
  cycles_total_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(duration / controller.period())));
  cycles_done_ = 0;
  start_time_ = controller.time();
}

MotionResult JointMove::cycle(ValController& controller, bool abort_requested) {
  // The sample in T and the commanded offset of the tool from its start, in T, for the report.
  CycleReport& report = controller.report();
  report_sample(report, read_sample_in_C(controller.cell(), Pose::Identity(), controller.time()), controller.time());
  report.moved_C = sim::offset_from_pose(X_WT_start_command_.inverse() * controller.X_WT_command());
  if (abort_requested) return MotionResult::finished(Outcome::abort);
  if (cycles_done_ >= cycles_total_) return MotionResult::finished(Outcome::reached);
  ++cycles_done_;
  const double s = smooth_profile(static_cast<double>(cycles_done_) / static_cast<double>(cycles_total_));
  return MotionResult::set_point(q_start_ + s * (q_target_ - q_start_));
}

void JointMove::complete(const ValController& controller, Completion& c) const {
  c.cycles = cycles_done_;
  c.elapsed = controller.time() - start_time_;
  c.end_time = controller.time();
}

std::string StraightMove::describe() const {
  return std::string(thresholds_C_.isZero() ? "moves" : "guarded-move") +
         " target=" + format_vector6(to_paper_offset(sim::offset_from_pose(X_WT_target_))) +
         " threshold=" + format_vector6(to_paper_wrench(thresholds_C_)) +
         " frame=" + format_vector6(to_paper_offset(sim::offset_from_pose(X_TC_))) +
         " timeout=" + std::to_string(timeout_);
}

}  // namespace armmon::daemon
