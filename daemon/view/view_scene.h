// SPDX-License-Identifier: Apache-2.0
// The cell as the browser draws it, sent once per connection (meshcat's way: geometry once, then poses): the
// PUMA's DH table and base, the gripper and the peg with its real outline and tip chamfer, the block with the
// hole's real outline, chamfer and depth, the vision estimate as a ghost outline, the target point. Built from a
// live cell or from a trace's header (view_trace.h); written as JSON in the paper's units (mm, degrees).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/types.h"

namespace armmon::sim {
class Cell;
class Section;
}

namespace armmon::daemon::view {

struct SceneGeometry {
  std::string mode = "live";          ///< live or replay
  std::string title;                  ///< the status line's first words (the trace's name, or "live")
  std::string timing = "paper";       ///< the timing profile's name
  std::string configuration = "ruf";  ///< the arm's l/r u/d n/f
  bool truth = false;                 ///< ground truth shown (--scoring yes, or a trace's own columns)
  Pose X_W0 = Pose::Identity();       ///< m
  Pose X_FT = Pose::Identity();       ///< m
  double gripper_length = 0.05, peg_length = 0.08, peg_tip_chamfer = 0.0015;  ///< m
  std::vector<Eigen::Vector2d> peg_outline;   ///< m, in T's xy (the section's centred frame)
  Eigen::Vector2d target_point = Eigen::Vector2d::Zero();  ///< m, in the peg's section
  std::vector<Eigen::Vector2d> hole_outline;  ///< m, in K's xy (the block's top face)
  double clearance = 0.25e-3, hole_depth = 0.025, hole_chamfer = 0.002;  ///< m
  double block_half_width = 0.06, block_height = 0.05;                   ///< m
  Pose X_WK = Pose::Identity();             ///< the block as drawn: the truth with `truth`, else the nominal pose
  std::optional<Pose> X_WH_estimate;        ///< the vision system's estimate of the hole (its persistent error)
  double nominal_top_z = 0.5;               ///< m: the block's top face as cell-info gives it (the depth the arm knows)
};

/// The geometry of a live cell. With truth the block is drawn where it really is; without, where the nominal
/// cell (cell-info) puts it: the view then shows nothing the strategy may not know.
SceneGeometry geometry_of(const sim::Cell& cell, const std::string& timing, bool truth);

/// Fills the outlines (peg, hole, target point) from a peg shape and the hole's numbers; throws ShapeError.
void set_outlines(SceneGeometry& g, const sim::Section& peg);

/// The scene message: {"type":"scene", ...}.
std::string scene_json(const SceneGeometry& g);

/// Appends a JSON number (finite: %.6g; not finite: null), an array of them, a JSON string.
void put_number(std::string& out, double v);
void put_numbers(std::string& out, const double* v, std::size_t n);
void put_string(std::string& out, const std::string& s);

}  // namespace armmon::daemon::view
