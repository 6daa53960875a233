// SPDX-License-Identifier: Apache-2.0
// A bayonet's hole: a round bore (an ExtrudedHole: 45° chamfer, flat bottom) with N L-slots cut into its wall,
// and its exact signed distance. SI units (m, rad), block frame K (origin on the hole's axis in the top face, +z up).
//
// Slot k, at angle alpha_k = phase + 2 pi k / N about K's z, is three void pieces, each convex:
//  - the entry: the box {0 <= x' <= outer_radius, |y'| <= width / 2} x {z >= -foot_depth} in the slot's frame
//    (x' along alpha_k), open through the top face; its floor at -foot_depth is the slot's foot;
//  - the turn: the circular sector of radius outer_radius from alpha_k to alpha_k + turn (turn signed about K's
//    z), over z in [-foot_depth, -foot_depth + width];
//  - the end: the entry's box turned to alpha_k + turn over the turn's heights, whose far side is the torque stop.
// A pin of diameter < width locks at the end: the turn's ceiling holds it against a pull.
//
// The material is the block minus the bore and every slot. At a point in the material its distance to the void
// is the smallest of its distances to the void's pieces, each exact for its convex piece (a box's, a sector's,
// times an interval in z: the 2-D and the 1-D distance combined, exact for a product of convex sets) and the
// bore's (exact in the material, extruded_hole.h): so the signed distance, the largest of the pieces' signed
// material distances, is EXACT everywhere in the material (penetration depths and normals). In free space it is a
// lower bound (each piece's own distance to its boundary, at most the distance to the material); 1-Lipschitz
// everywhere (a maximum of 1-Lipschitz functions).
#pragma once

#include <vector>

#include "sim/contact/extruded_hole.h"
#include "sim/contact/hole_distance.h"

namespace armmon::sim::contact {

struct BayonetSlots {
  int count = 3;                 ///< slots round the bore, evenly spaced
  double width = 3.5e-3;         ///< m: the entry's width and the turn's height
  double outer_radius = 18e-3;   ///< m from the hole's axis: the slots' outer wall
  double foot_depth = 14e-3;     ///< m below the top face: the entry's floor, the turn's floor
  double turn = -30 * M_PI / 180;  ///< rad about K's z (negative: clockwise seen from above)
  double phase = 0;              ///< rad, slot 0's angle about K's z from K's x
};

class BayonetHole final : public HoleDistance {
 public:
  /// bore_radius, depth, chamfer, block: the bore's (as ExtrudedHole). Throws ShapeError ("bayonet.slot...") when
  /// the slots do not fit: no slots, a turn not in (0, 90°] either way, an outer radius not beyond the chamfer's
  /// top outline or outside the block, a foot not below the turn's height or not above the bore's bottom, or
  /// slots that run into each other round the bore.
  BayonetHole(double bore_radius, double depth, double chamfer, double block_half_width, double block_height,
              const BayonetSlots& slots);

  double distance(const Vec3& p_K, Vec3* normal_K) const override;
  std::vector<EdgeChain> convex_edges(double spacing, double straight_spacing) const override;
  void bounds(Vec3* lo_K, Vec3* hi_K) const override;

  const BayonetSlots& slots() const { return slots_; }
  double bore_radius() const { return radius_; }

 private:
  // The largest of the slots' signed material distances (positive inside a slot), with its gradient.
  double slot_distance(const Vec3& p_K, Vec3* normal_K) const;

  ExtrudedHole bore_;
  double radius_;
  BayonetSlots slots_;
  std::vector<double> cos_, sin_;  // per slot: alpha_k
  double turn_cos_, turn_sin_;     // |turn|
};

}  // namespace armmon::sim::contact
