// SPDX-License-Identifier: Apache-2.0
// A blind hole extruded from a 2-D outline, with a 45° chamfer at the top and a flat bottom, in a block; its exact
// signed distance. SI units (m), block frame K (origin on the hole's axis in the top face, +z up).
//
// The material is the block minus the hole. The hole at height z in [-depth, 0] is the set of points within
// s(z) = max(0, z + chamfer) of the outline's region (the outline grown by s: Minkowski, so round a convex corner of
// the hole the chamfer is a 45° cone, the countersink's shape; at a reflex corner the two faces meet in a line).
// With u the outline's signed 2-D distance, the material is {u >= s(z)} beside the hole, everything under the
// bottom; in (u, z) it is the region of hole_profile(). Its 3-D distance is the (u, z)-plane distance:
//  - exact at every point in the material (penetration depths and normals), convex outline or not: the foot point
//    is reached along the outline's normal, on which u changes at rate 1;
//  - exact in free space for convex outlines; for a non-convex one a lower bound within a chamfer's width of a
//    reflex corner (where the nearest outline point jumps), exact elsewhere;
//  - 1-Lipschitz everywhere.
// The block's outer faces (its sides and underside) are far from any peg in the cell and are not part of the
// distance; bounds() reports them for the broad phase.
#pragma once

#include "sim/contact/hole_distance.h"
#include "sim/contact/outline.h"

namespace armmon::sim::contact {

class ExtrudedHole final : public HoleDistance {
 public:
  /// outline_K: the hole's outline in K's xy-plane (the clearance already included). Throws ShapeError for a
  /// non-positive depth, a chamfer outside [0, depth), or a block that does not hold the chamfer's top outline.
  ExtrudedHole(Outline outline_K, double depth, double chamfer, double block_half_width, double block_height);

  double distance(const Vec3& p_K, Vec3* normal_K) const override;
  /// The same distance and normal, bit for bit, and the outline's 2-D distance at p_K's xy that it came from (the
  /// contact engine's bounds: the material lies where that distance is >= 0 or below the bottom).
  double distance(const Vec3& p_K, Vec3* normal_K, OutlineDistance* outline_K) const;
  std::vector<EdgeChain> convex_edges(double spacing, double straight_spacing) const override;
  void bounds(Vec3* lo_K, Vec3* hi_K) const override;

  const Outline& outline() const { return outline_; }
  double depth() const { return depth_; }
  double chamfer() const { return chamfer_; }

 private:
  Outline outline_;
  double depth_, chamfer_, half_width_, height_;
};

}  // namespace armmon::sim::contact
