// SPDX-License-Identifier: Apache-2.0
#include "sim/push_replay.h"

namespace armmon::sim {

PushReplay push_replay_bodies(const Cell& cell) {
  const CellSettings& s = cell.actual_settings();
  PushReplay r(cell.peg_geometry(), cell.hole_geometry());
  r.X_WK = cell.X_WK();
  r.X_WH = cell.X_WH();
  // As Cell::build_world places it.
  r.X_WTable = Pose(Eigen::Translation3d(cell.settings().hole_top_W + Eigen::Vector3d(0, 0, -s.block_height - kTableHalfThickness)));
  r.table_half_extents = Eigen::Vector3d(kTableHalfWidth, kTableHalfWidth, kTableHalfThickness);
  r.X_BT = cell.X_BT();
  r.X_BE = cell.X_BE();
  r.X_FE = cell.X_FE();
  r.payload_mass = s.payload_mass;
  r.payload_inertia = s.payload_inertia;
  r.friction = s.friction;
  r.contact_margin = s.contact_margin;
  r.gravity_W = s.sensor.gravity_W;
  r.stiffness = cell.spring_stiffness();  // the flange spring, or the servo arm's grasp and sensor
  r.damping = cell.spring_damping();
  r.physics_step = s.physics_step;
  r.backend = s.contact;
  r.X_WB_start = cell.X_WB_peg();
  r.payload_twist_start = cell.peg_twist_W();
  return r;
}

FlangeSample flange_sample(const Cell& cell) { return FlangeSample{cell.arm().X_WF(), cell.flange_twist_W()}; }

}  // namespace armmon::sim
