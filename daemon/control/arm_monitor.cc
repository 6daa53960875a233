// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/arm_monitor.h"

#include "daemon/control/units.h"
#include "sim/spatial.h"

namespace armmon::daemon {

MComplyMotion::MComplyMotion(const MComplyParameters& parameters, const Pose& X_TC)
    : parameters_(parameters), X_TC_(X_TC), twist_C_to_T_(sim::twist_transform_matrix(X_TC)) {}

void MComplyMotion::start(ValController& controller) {
  X_WC_start_arm_ = controller.cell().X_WT_arm() * X_TC_;
  state_ = MComplyState{};
  step_ = MComplyStep{};
  sample_ = MonitorSample{};
}

MotionResult MComplyMotion::cycle(ValController& controller, bool abort_requested) {
  sample_ = read_sample_in_C(controller.cell(), X_TC_, controller.time());
  if (sample_.valid && sample_.wrench_C.allFinite()) peak_ = peak_.cwiseMax(sample_.wrench_C.cwiseAbs());
  step_ = mcomply_step(parameters_, state_, sample_.wrench_C, sample_.saturated, controller.period(), abort_requested);
  CycleReport& report = controller.report();
  report_sample(report, sample_, controller.time());
  report.moved_C = state_.moved;
  if (step_.reason != StopReason::none) return MotionResult::finished(outcome_of(step_.reason), step_.axis, step_.cause);
  // The ALTER port works in the tool frame.
  return MotionResult::alter(twist_C_to_T_ * step_.alter, parameters_.cumulative);
}

void MComplyMotion::accepted(ValController& controller) {
  state_ = advance(state_, step_, controller.period());
  controller.report().moved_C = state_.moved;
}

void MComplyMotion::complete(const ValController& controller, Completion& c) const {
  c.wrench_C = sample_.wrench_C;
  c.sample_time = sample_.valid ? sample_.measured_at : -1;
  c.end_time = controller.time();
  c.moved_C = state_.moved;
  c.displacement_C = sim::offset_from_pose(X_WC_start_arm_.inverse() * (controller.cell().X_WT_arm() * X_TC_));
  c.cycles = state_.cycles;
  c.elapsed = state_.elapsed;
  c.peak_wrench_C = peak_;
}

std::string MComplyMotion::describe() const {
  const Matrix6 a = to_paper_accommodation(parameters_.accommodation);
  const Matrix6 off = a - Matrix6(a.diagonal().asDiagonal());
  std::string out = std::string("mcomply gain=") + format_vector6(a.diagonal());
  if (off.cwiseAbs().maxCoeff() > 0) out += " accommodation=full";
  out += " bias=" + format_vector6(to_paper_offset(parameters_.bias)) +
         " threshold=" + format_vector6(to_paper_wrench(parameters_.threshold)) +
         " constraint=" + format_vector6(to_paper_offset(parameters_.constraint)) +
         " max_speed=" + format_vector6(to_paper_offset(parameters_.max_speed)) +
         " frame=" + format_vector6(to_paper_offset(sim::offset_from_pose(X_TC_))) +
         " timeout=" + std::to_string(parameters_.timeout) + (parameters_.cumulative ? " mode=dashpot" : " mode=spring");
  // Only a ramped start says so: a step's row stays the paper's.
  if (parameters_.start_ramp.maxCoeff() > 0) out += " start_ramp=" + format_vector6(parameters_.start_ramp);
  return out;
}

}  // namespace armmon::daemon
