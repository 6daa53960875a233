// SPDX-License-Identifier: Apache-2.0
// The "target point" of a peg's cross-section (paper, sections IV and V): the point the oriented insertion leads
// with. The peg is shifted and tilted so this point goes over and into the hole first, is driven into its
// matching point of the hole, and the contact forces and torques there turn the peg into alignment.
//
// The rules, in order (SI: m, rad; the section's centred frame):
//   1. A circle has no preferred point and needs no orientation: the +x point, needs_orientation = false.
//   2. Otherwise the point of smallest radius of curvature wins, a corner counting as radius 0. So a corner
//      always beats a curved point (a D's corners beat its arc), and a smooth section (an ellipse) takes the
//      point where its curvature is greatest (an end of its major axis, radius minor^2 / (2 major)). Why one
//      rule: what the target point must do (section V) is locate the peg against its matching point of the
//      hole and turn it as the two are pressed together. A corner pressed into its matching corner is
//      caught between two walls: it cannot slide sideways, and turning about it brings one edge against a
//      wall, so the walls' forces both centre it and orient it. A curved point pressed into a matching
//      curve is held the more sharply the tighter the curve; the corner is the limit of radius 0, which is
//      why the paper's two statements (smallest interior angle for polygons, smallest radius of curvature
//      for smooth shapes) are one.
//   3. Among corners, the smallest interior angle (the paper's rule for polygons, as the isosceles triangle
//      of its figure 2): the sharper the corner, the deeper it enters the hole's corner before an edge
//      touches, and the less it can turn there.
//   4. Ties: candidates within kAngleTieTolerance of the smallest angle (or, on a smooth curve, equal
//      radius of curvature) are ranked by distance from the centroid, farthest first (within 1e-9 of the
//      section's circumradius): the farther the point, the longer the lever arm of the contact forces about
//      the peg's axis, so the stronger the aligning torque. What is left is broken by the polar angle from
//      +x, measured counter-clockwise in [0, 2 pi), smallest first. For a symmetric section the points
//      left are images of one another under its symmetry and equally good (symmetric_tie).
//   5. No usable target point: a polygon whose sharpest corner turns by less than kMinCornerTurn (interior
//      angle above 179 deg) is round for every practical purpose (only polygons of more than 360 vertices
//      can be); target_point() throws TargetPointError saying so and suggesting a circle. A self-intersecting
//      or degenerate polygon never becomes a Section: Section::make throws ShapeError.
//   6. A non-convex polygon (an L, a T, a cross, a star, a U): the candidates are the corners of its convex
//      hull that are corners of the section (the hull's vertices); rules 3 to 5 choose among them. A re-entrant
//      corner, or a convex corner on a hull edge (a U's at the mouth of its slot), cannot reach the hole's matching
//      corner first.
#pragma once

#include <string>

#include <Eigen/Core>

#include "sim/shape.h"

namespace armmon::sim {

/// Corners whose interior angles differ from the smallest by at most this much (rad) tie.
inline constexpr double kAngleTieTolerance = 1e-6;
/// The least turn (rad) of the sharpest corner for a polygon to have a usable target point: 1 degree.
inline constexpr double kMinCornerTurn = 3.14159265358979323846 / 180;

/// Thrown when a section has no usable target point; what() says why. A ShapeError, so scripts see bad-shape.
class TargetPointError : public ShapeError {
 public:
  using ShapeError::ShapeError;
};

struct TargetPoint {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();      ///< on the boundary, in the section's recentred frame (m)
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX(); ///< unit, from the centroid toward point: the way the strategy leads
  double interior_angle = 0;       ///< rad, at the point: a corner's angle, pi for a smooth point
  double radius_of_curvature = 0;  ///< m: 0 at a corner
  std::string reason;              ///< one sentence, e.g. "vertex 2 has the smallest interior angle (30.5 deg)"
  bool symmetric_tie = false;      ///< several candidates survived the distance rule; the polar angle chose
  int candidates = 1;              ///< points tied on the rule's value (angle or curvature); 0 for a circle (all)
  bool needs_orientation = true;   ///< false for a circle: any point serves, the peg need not be turned
  int vertex = -1;                 ///< a corner's index in section.outline() (from 0); -1 for a smooth point
};

/// The target point of a section by the rules above. Deterministic. Throws TargetPointError when there is
/// no usable one.
TargetPoint target_point(const Section& section);

}  // namespace armmon::sim
