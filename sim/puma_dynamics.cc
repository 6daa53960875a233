// SPDX-License-Identifier: Apache-2.0
#include "sim/puma_dynamics.h"

#include <cmath>

#include "sim/puma_kinematics.h"

namespace armmon::sim {

const std::array<LinkDynamics, 6>& puma560_dynamics() noexcept {
  // Tc: Corke gives [-, +] directions, e.g. [0.395, -0.435]; the mean magnitude is used (a symmetric model).
  static const std::array<LinkDynamics, 6> links{{
      {0.0, {0, 0, 0}, {0, 0.35, 0}, 200e-6, -62.6111, 1.48e-3, 0.5 * (0.395 + 0.435)},
      {17.4, {-0.3638, 0.006, 0.2275}, {0.13, 0.524, 0.539}, 200e-6, 107.815, 0.817e-3, 0.5 * (0.126 + 0.071)},
      {4.8, {-0.0203, -0.0141, 0.070}, {0.066, 0.086, 0.0125}, 200e-6, -53.7063, 1.38e-3, 0.5 * (0.132 + 0.105)},
      {0.82, {0, 0.019, 0}, {1.8e-3, 1.3e-3, 1.8e-3}, 33e-6, 76.0364, 71.2e-6, 0.5 * (11.2e-3 + 16.9e-3)},
      {0.34, {0, 0, 0}, {0.3e-3, 0.4e-3, 0.3e-3}, 33e-6, 71.923, 82.6e-6, 0.5 * (9.26e-3 + 14.5e-3)},
      {0.09, {0, 0, 0.032}, {0.15e-3, 0.15e-3, 0.04e-3}, 33e-6, 76.686, 36.7e-6, 0.5 * (3.96e-3 + 10.5e-3)},
  }};
  return links;
}

double reflected_inertia(const LinkDynamics& link) noexcept { return link.gear_ratio * link.gear_ratio * link.motor_inertia; }
double joint_viscous_friction(const LinkDynamics& link) noexcept { return link.gear_ratio * link.gear_ratio * link.viscous_motor; }
double joint_coulomb_friction(const LinkDynamics& link) noexcept { return std::abs(link.gear_ratio) * link.coulomb_motor; }

namespace {

// Newton-Euler with the arm at rest (no velocity terms): the torques that give joint accelerations qdd while the
// base accelerates at a_0 (gravity enters as a_0 = -g). Everything in frame 0; O(n²), fixed size.
JointVector rne_at_rest(const JointVector& q, const JointVector& qdd, const Eigen::Vector3d& a_0, bool reflected,
                        const ToolLoad& tool) noexcept {
  const auto& dyn = puma560_dynamics();
  const std::array<Pose, 7> X = puma_fk_frames(q);
  std::array<Eigen::Vector3d, 7> force, moment_com, com;  // per body (6 links + the tool), at its centre of mass
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  for (int k = 0; k < 7; ++k) {
    const int link = k < 6 ? k : 5;
    if (k < 6) alpha += X[k].linear().col(2) * qdd[k];
    const Eigen::Matrix3d R = X[link + 1].linear();
    const double mass = k < 6 ? dyn[k].mass : tool.mass;
    const Eigen::Vector3d inertia = k < 6 ? dyn[k].inertia_i : tool.inertia_F;
    com[k] = X[link + 1] * (k < 6 ? dyn[k].com_i : tool.com_F);
    Eigen::Vector3d a = a_0;
    for (int j = 0; j <= link; ++j) a += X[j].linear().col(2).cross(com[k] - X[j].translation()) * qdd[j];
    force[k] = mass * a;
    moment_com[k] = R * inertia.asDiagonal() * R.transpose() * alpha;
  }
  JointVector tau;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d z = X[i].linear().col(2), p = X[i].translation();
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int k = i; k < 7; ++k) n += moment_com[k] + (com[k] - p).cross(force[k]);
    tau[i] = z.dot(n) + (reflected ? reflected_inertia(dyn[i]) * qdd[i] : 0.0);
  }
  return tau;
}

}  // namespace

JointVector puma_gravity_torques(const JointVector& q, const Eigen::Vector3d& g_0, const ToolLoad& tool) noexcept {
  return rne_at_rest(q, JointVector::Zero(), -g_0, false, tool);
}

Matrix6 puma_mass_matrix(const JointVector& q, bool reflected, const ToolLoad& tool) noexcept {
  Matrix6 M;
  for (int j = 0; j < 6; ++j) M.col(j) = rne_at_rest(q, JointVector::Unit(j), Eigen::Vector3d::Zero(), reflected, tool);
  return M;
}

}  // namespace armmon::sim
