// SPDX-License-Identifier: Apache-2.0
// The PUMA 560's nominal rigid-body model, Corke's data (design §6): link masses, centres of mass and inertias,
// motor inertias, gear ratios and friction, with a Newton-Euler routine for the gravity load and the joint-space
// mass matrix. What the servo's gravity feed-forward and its gain design know of the arm; the multibody in
// puma_arm.cc is built from the same table. In-cycle functions neither allocate nor throw.
#pragma once

#include <array>

#include "sim/types.h"

namespace armmon::sim {

/// One link of Corke's Puma560 (roboticstoolbox models/DH/Puma560.py), SI; friction measured at the motor.
struct LinkDynamics {
  double mass;                 ///< kg
  Eigen::Vector3d com_i;       ///< m, centre of mass in DH frame i
  Eigen::Vector3d inertia_i;   ///< kg m², principal, about the centre of mass, in DH frame i's axes
  double motor_inertia;        ///< kg m², Jm (at the motor)
  double gear_ratio;           ///< G (motor turns per joint turn, signed)
  double viscous_motor;        ///< N·m·s/rad at the motor, B
  double coulomb_motor;        ///< N·m at the motor: the mean of Corke's Tc for the two directions
};

const std::array<LinkDynamics, 6>& puma560_dynamics() noexcept;

/// The motor's inertia seen at the joint, G²·Jm (kg m²).
double reflected_inertia(const LinkDynamics& link) noexcept;
/// Joint-side viscous friction G²·B (N·m·s/rad) and Coulomb friction |G|·Tc (N·m).
double joint_viscous_friction(const LinkDynamics& link) noexcept;
double joint_coulomb_friction(const LinkDynamics& link) noexcept;

/// A load carried by the flange: mass (kg) at a centre of mass in F (m), principal inertia about it in F's axes.
struct ToolLoad {
  double mass = 0;
  Eigen::Vector3d com_F = Eigen::Vector3d::Zero();
  Eigen::Vector3d inertia_F = Eigen::Vector3d::Zero();
};

/// The joint torques (N·m) that hold the arm still at q against gravity g_0 (m/s², in DH frame 0), Corke's
/// gravload: at qz, (0, 37.4837, 0.2489, 0, 0, 0) with standard gravity.
JointVector puma_gravity_torques(const JointVector& q, const Eigen::Vector3d& g_0, const ToolLoad& tool = {}) noexcept;

/// The joint-space mass matrix M(q) (kg m²), with the motors' reflected inertia on the diagonal when asked.
Matrix6 puma_mass_matrix(const JointVector& q, bool reflected, const ToolLoad& tool = {}) noexcept;

}  // namespace armmon::sim
