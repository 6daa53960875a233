// SPDX-License-Identifier: Apache-2.0
#include "sim/world_layout.h"

#include <cmath>

namespace armmon::sim {

const char* to_string(StartPose start) { return start == StartPose::home ? "home" : "over-hole"; }

bool parse_start_pose(const std::string& name, StartPose* start) {
  if (name == "over-hole") *start = StartPose::over_hole;
  else if (name == "home") *start = StartPose::home;
  else return false;
  return true;
}

const char* to_string(BlockPlacement placement) { return placement == BlockPlacement::drawn ? "drawn" : "fixed"; }

bool parse_block_placement(const std::string& name, BlockPlacement* placement) {
  if (name == "fixed") *placement = BlockPlacement::fixed;
  else if (name == "drawn") *placement = BlockPlacement::drawn;
  else return false;
  return true;
}

Pose home_tool_pose(const Eigen::Vector3d& region_centre_W) {
  constexpr double kAbove = 0.250, kAside = 0.250;  // m
  Pose X(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));  // tool z pointing down, as over the hole
  X.translation() = region_centre_W + Eigen::Vector3d(0, kAside, kAbove);
  return X;
}

BlockPose draw_block_pose(const Eigen::Vector3d& region_centre_W, double symmetry_period, Rng stream) {
  BlockPose b;
  const double x = stream.uniform(-kBlockRegionHalfSize, kBlockRegionHalfSize);
  const double y = stream.uniform(-kBlockRegionHalfSize, kBlockRegionHalfSize);
  const double period = symmetry_period > 0 ? symmetry_period : 2 * M_PI;
  b.yaw = stream.uniform(0.0, period);
  b.hole_top_W = region_centre_W + Eigen::Vector3d(x, y, 0);
  return b;
}

}  // namespace armmon::sim
