// SPDX-License-Identifier: Apache-2.0
#include "sim/wrist_spring.h"

namespace armmon::sim {
namespace {

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

WristSpringWrench wrist_spring(const WristSpringState& s, const Vector6& k, const Vector6& damping) {
  const Eigen::Matrix3d R_WE = s.X_WE_flange.rotation();
  // Pulls the payload's attachment point towards the flange's. Error and rates in E's axes.
  const Eigen::Vector3d position_error_E = R_WE.transpose() * (s.X_WE_flange.translation() - s.X_WE_peg.translation());
  const Eigen::Vector3d rotation_error_E =
      R_WE.transpose() * rotation_vector(s.X_WE_flange.rotation() * s.X_WE_peg.rotation().transpose());
  const Eigen::Vector3d v_peg_E_W = s.v_com_W + s.w_peg_W.cross(s.X_WE_peg.translation() - s.p_com_W);
  const Eigen::Vector3d velocity_error_E = R_WE.transpose() * (s.v_flange_W - v_peg_E_W);
  const Eigen::Vector3d rate_error_E = R_WE.transpose() * (s.w_flange_W - s.w_peg_W);

  const Eigen::Vector3d force_E = k.head<3>().cwiseProduct(position_error_E) + damping.head<3>().cwiseProduct(velocity_error_E);
  const Eigen::Vector3d torque_E = k.tail<3>().cwiseProduct(rotation_error_E) + damping.tail<3>().cwiseProduct(rate_error_E);
  const Eigen::Vector3d force_W = R_WE * force_E;
  const Eigen::Vector3d torque_W = R_WE * torque_E;

  WristSpringWrench out;
  out.force_W = force_W;
  out.torque_at_com_W = torque_W + (s.X_WE_peg.translation() - s.p_com_W).cross(force_W);
  out.reaction_W << -force_W, -torque_W;
  out.wrench_E << -force_E, -torque_E;
  return out;
}

}  // namespace armmon::sim
