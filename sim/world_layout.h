// SPDX-License-Identifier: Apache-2.0
// Where the work is and where the arm starts (issue #13.1; docs/cell.md "The world"): the block's pose on the table,
// fixed or drawn per trial from a documented region, and the arm's start, over the hole (the low-level MCOMPLY
// fixture of the paper's figure 1a) or at a home pose well clear of the work (what a strategy starts from).
#pragma once

#include <string>

#include "sim/rng.h"
#include "sim/types.h"

namespace armmon::sim {

enum class StartPose {
  over_hole,  ///< tool vertical over the TRUE hole, start_height above its top face (MCOMPLY tests, the paper's runs)
  home,       ///< the home pose (home_tool_pose()), which knows nothing of the block
};
const char* to_string(StartPose start);
/// "over-hole" or "home"; false for anything else.
bool parse_start_pose(const std::string& name, StartPose* start);

enum class BlockPlacement {
  fixed,  ///< the block where the settings put it (hole_top_W, hole_yaw)
  drawn,  ///< per trial, uniform over the region around hole_top_W (block_region_half_size) and yaw over a period
};
const char* to_string(BlockPlacement placement);
/// "fixed" or "drawn"; false for anything else.
bool parse_block_placement(const std::string& name, BlockPlacement* placement);

/// Half the side of the square of the table the hole's centre is drawn from, m: 60 mm, a 120 x 120 mm region.
inline constexpr double kBlockRegionHalfSize = 0.060;

/// The home pose of the tool frame T in W: tool pointing straight down, 250 mm above the table's work surface
/// (the block's nominal top face) and 250 mm to the side of the block region's centre towards the robot's left, so
/// it is 190 mm clear of the region's nearest edge and above every part of the block the region allows.
/// @param region_centre_W the nominal hole's centre on the top face (CellSettings::hole_top_W).
Pose home_tool_pose(const Eigen::Vector3d& region_centre_W);

/// A drawn block pose: the hole's centre on the top face in W and its yaw about W's z.
struct BlockPose {
  Eigen::Vector3d hole_top_W = Eigen::Vector3d::Zero();
  double yaw = 0;  ///< rad, in [0, symmetry period)
};
/// Draws the hole's centre uniform over the square region around region_centre_W (same height) and the yaw
/// uniform over [0, symmetry_period) (2 pi when the period is 0: a circle). Three draws from `stream`.
BlockPose draw_block_pose(const Eigen::Vector3d& region_centre_W, double symmetry_period, Rng stream);

}  // namespace armmon::sim
