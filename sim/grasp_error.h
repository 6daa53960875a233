// SPDX-License-Identifier: Apache-2.0
// The peg as the gripper really holds it (`--grasp-error DEG,MM`; docs/cell.md "The grasp"): per trial the peg
// sits in the jaws tilted by up to DEG about a drawn horizontal axis through the top of the peg, and offset sideways
// by up to MM. The arm, the controller and the sensor's tool frame keep the nominal grasp (what the strategy knows,
// `cell-info`); only the physics (the peg's body, its contact shapes) and the truth hold the drawn one.
#pragma once

#include <string>

#include "sim/rng.h"
#include "sim/types.h"

namespace armmon::sim {

/// The bounds a trial's grasp error is drawn within (SI). Both 0 (the default): the nominal grasp, nothing drawn.
struct GraspErrorBound {
  double tilt = 0;    ///< rad
  double offset = 0;  ///< m
  bool any() const { return tilt > 0 || offset > 0; }
};

/// The largest bounds a grasp takes: past them the peg would not sit in the jaws (docs/cell.md).
inline constexpr double kGraspTiltLimit = 10.0;   // degrees
inline constexpr double kGraspOffsetLimit = 5.0;  // mm

/// Reads "DEG,MM" (two numbers >= 0, within the limits). Throws std::invalid_argument with a one-line message that
/// does not name the option (the caller does).
GraspErrorBound parse_grasp_error(const std::string& text);

/// What one trial drew (truth).
struct Grasp {
  double tilt = 0;       ///< rad, the peg's axis from the flange's z
  double tilt_axis = 0;  ///< rad, the horizontal axis it tilts about, from the flange's x
  Eigen::Vector2d offset_F = Eigen::Vector2d::Zero();  ///< m, the peg's top sideways in the flange's x y
};

/// Draws a trial's grasp from `stream` (its own sub-stream of the seed): four uniform draws whatever the bounds (the
/// tilt in [0, bound), its axis's direction, the offset in [0, bound), its direction), so nothing else shifts; with
/// both bounds 0 nothing is drawn and the grasp is the nominal one.
Grasp draw_grasp(const GraspErrorBound& bound, Rng stream);

/// The peg's true tip frame T in the flange frame F under grasp `g`: the nominal one (gripper_length + peg_length
/// down the flange's z) with the peg turned by the tilt about the point at its top, then moved by the offset.
Pose grasped_tool_frame(double gripper_length, double peg_length, const Grasp& g);

}  // namespace armmon::sim
