// SPDX-License-Identifier: Apache-2.0
// The wrist's six-axis spring-damper (ComplianceSettings in sim/cell.h) as a law of the two frames it joins: the
// sensing element E on the flange and its twin on the payload. Cell applies it to Bullet's payload; the MuJoCo
// comparison (sim/mujoco) applies the same function to its own, so both engines see the same spring.
#pragma once

#include "sim/types.h"

namespace armmon::sim {

/// The two attachment frames and their velocities, all in W.
struct WristSpringState {
  Pose X_WE_flange = Pose::Identity();  ///< E on the flange
  Pose X_WE_peg = Pose::Identity();     ///< E on the payload (where the spring is relaxed: the same as the flange's)
  Eigen::Vector3d v_flange_W = Eigen::Vector3d::Zero();  ///< m/s of E on the flange
  Eigen::Vector3d w_flange_W = Eigen::Vector3d::Zero();  ///< rad/s of the flange
  Eigen::Vector3d p_com_W = Eigen::Vector3d::Zero();     ///< m, the payload's centre of mass
  Eigen::Vector3d v_com_W = Eigen::Vector3d::Zero();     ///< m/s of the payload's centre of mass
  Eigen::Vector3d w_peg_W = Eigen::Vector3d::Zero();     ///< rad/s of the payload
};

struct WristSpringWrench {
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();          ///< N on the payload
  Eigen::Vector3d torque_at_com_W = Eigen::Vector3d::Zero();  ///< N·m on the payload about its centre of mass
  Vector6 reaction_W = Vector6::Zero();                        ///< on the flange, at E
  Vector6 wrench_E = Vector6::Zero();  ///< the sensor's convention: the environment's wrench on the peg, at E in E
};

/// Stiffness (N/m, N·m/rad) and damping (N s/m, N·m s/rad) per axis of E. Explicit: the caller applies the result
/// through the next step. Allocation-free.
WristSpringWrench wrist_spring(const WristSpringState& s, const Vector6& stiffness, const Vector6& damping);

}  // namespace armmon::sim
