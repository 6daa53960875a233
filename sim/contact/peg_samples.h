// SPDX-License-Identifier: Apache-2.0
// Where a peg can touch: chains of points along its convex edges, fixed in its frame P (tip face at z = 0, +z out
// of the tip). SI units (m).
//
// The peg's convex edges are the rims of its tip face (z = 0), of its chamfer's foot (z = -chamfer) and of its back
// face (z = -length) and, for a section with corners, the vertical edges through them and the chamfer's slanted
// corner lines. Each is sampled at most `spacing` apart, with every corner of the section. The peg's faces are
// convex, so a face of the peg touches a face of the block first along these edges, and touches a rim of the
// block where the block's own edge chains (HoleDistance::convex_edges) meet the peg's exact distance.
//
// A non-convex (polygonal) peg: its tip's rim is its outline eroded by the chamfer (an arc round each re-entrant
// corner, as the exact distance has it), and only its convex corners carry vertical and slanted chains; a
// re-entrant corner's edges are concave, met only by the block's convex edges (sampled on the block).
//
// What can fall between two samples: on a straight edge against a flat face, nothing (the distance to a plane is
// linear along a line); on a curved rim of radius R against a face, the sagitta, at most spacing^2 / (8 R)
// (12.5 µm for 1 mm on a 10 mm radius; far less against the concave wall of a round hole, where the gap grows
// only as clearance / R). Where a chain crosses an edge of the block (the normal turns between two samples), the
// engine adds the crossing point of the two faces' planes along the chord: the deepest point of a straight edge
// across a convex corner, exactly.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sim/shape.h"

namespace armmon::sim::contact {

/// A run of points along one edge.
struct Chain {
  int begin = 0, end = 0;  ///< [begin, end) into the points
  bool closed = false;     ///< the last point joins the first
};

struct PegSamples {
  std::vector<Eigen::Vector3d> points_P;  ///< m; a point's index is its persistent contact id
  std::vector<Chain> chains;
  double spacing = 0, straight_spacing = 0;  ///< m, as asked
};

struct PegPins;

/// m: how far a flat face may lie from a bayonet pin's side between two of its sampled generators (peg_pins.h).
inline constexpr double kPinSagitta = 5e-6;

/// Samples of a peg of this section (P's xy is the section's frame), length and 45° tip chamfer (m): at most
/// `spacing` apart on curved edges, `straight_spacing` on straight ones; with a bayonet's pins, theirs too
/// (peg_pins.h, within kPinSagitta).
PegSamples sample_peg(const Section& section, double length, double tip_chamfer, double spacing,
                      double straight_spacing, const PegPins& pins);
PegSamples sample_peg(const Section& section, double length, double tip_chamfer, double spacing,
                      double straight_spacing);

}  // namespace armmon::sim::contact
