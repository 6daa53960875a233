// SPDX-License-Identifier: Apache-2.0
// A push of the cell as data, for another engine to replay (the MuJoCo comparison, sim/mujoco): the bodies and the
// wrist spring exactly as the cell built them, the payload's state where the recording starts, and the flange's
// path step by step. Another engine that builds these bodies, starts the payload there and drives the spring's
// flange end along the path meets the same push without the arm: the arm's motion is replayed, not simulated.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/cell.h"
#include "sim/collision_geometry.h"
#include "sim/types.h"

namespace armmon::sim {

/// The flange end of the wrist spring after one physics step.
struct FlangeSample {
  Pose X_WF = Pose::Identity();
  Vector6 twist_W = Vector6::Zero();  ///< m/s of F's origin, rad/s
};

struct PushReplay {
  PushReplay(const PegGeometry& peg_, const HoleGeometry& hole_) : peg(peg_), hole(hole_) {}
  // The bodies and the spring, from the cell (its actual settings).
  PegGeometry peg;
  HoleGeometry hole;
  Pose X_WK = Pose::Identity();     ///< the block
  Pose X_WH = Pose::Identity();     ///< the hole's frame (z into the hole)
  Pose X_WTable = Pose::Identity();  ///< the table's centre
  Eigen::Vector3d table_half_extents = Eigen::Vector3d::Zero();
  Pose X_BT = Pose::Identity(), X_BE = Pose::Identity(), X_FE = Pose::Identity();
  double payload_mass = 0;                                 ///< kg
  Eigen::Vector3d payload_inertia = Eigen::Vector3d::Zero();  ///< kg m², principal, in B's axes
  double friction = 0;
  double contact_margin = 0;  ///< m, Bullet's
  Eigen::Vector3d gravity_W = Eigen::Vector3d::Zero();
  Vector6 stiffness = Vector6::Zero(), damping = Vector6::Zero();
  double physics_step = 0;
  ContactBackend backend = ContactBackend::exact;  ///< the recorded run's

  // The recording. flange[k] is the flange after the k-th recorded step (flange[0]: at the start).
  Pose X_WB_start = Pose::Identity();
  Vector6 payload_twist_start = Vector6::Zero();
  std::vector<FlangeSample> flange;
  std::int64_t window_start = 0;  ///< the step (index into flange) at which the timed window starts: first contact
  std::int64_t window_steps = 0;

  // The recorded run's end (truth), for the agreement check.
  Pose X_HT_end = Pose::Identity();
  Vector6 wrench_E_end = Vector6::Zero();  ///< the spring's, in the sensor's convention
  double deepest_penetration = 0;          ///< m, over the window
};

/// The bodies and the spring of `cell`, without the recording.
PushReplay push_replay_bodies(const Cell& cell);
/// The spring's flange end of `cell` now.
FlangeSample flange_sample(const Cell& cell);

}  // namespace armmon::sim
