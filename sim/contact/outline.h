// SPDX-License-Identifier: Apache-2.0
// A closed 2-D outline made of exact edges (segments, circular arcs, elliptical arcs), convex or not, and its
// exact signed distance. SI units (m, rad). The contact engine's 2-D core: a hole or a peg is an outline
// extruded along z with a profile (see extruded_hole.h, peg_distance.h).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sim/shape.h"

namespace armmon::sim::contact {

using Vec2 = Eigen::Vector2d;

/// One edge, traversed counter-clockwise round the enclosed region (the region lies on its left).
struct Edge {
  enum class Kind { kSegment, kCircularArc, kEllipticalArc };
  Kind kind = Kind::kSegment;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();  ///< segment: start and end (m)
  Vec2 centre = Vec2::Zero();               ///< arcs: centre (m)
  double rx = 0, ry = 0;                    ///< arcs: semi-axes along x and y (m); equal for a circular arc
  double start = 0, sweep = 0;              ///< arcs: start parameter and counter-clockwise sweep (rad), 0 < sweep <= 2 pi
  /// Point at parameter t (arcs: centre + (rx cos t, ry sin t)); for segments t in [0, 1].
  Vec2 point(double t) const;
  Vec2 start_point() const;
  Vec2 end_point() const;
};

/// An edge's end points, kept (an arc's cost a sine and a cosine each), and for a circular arc its middle's
/// direction from the centre and the cosines of its half sweep less and plus a margin (Outline::distance's notes).
struct EdgeEnds {
  Vec2 start = Vec2::Zero(), end = Vec2::Zero();
  Vec2 middle = Vec2::UnitX();
  double cos_inside = 2;    ///< above any cosine: no shortcut
  double cos_outside = -2;  ///< below any cosine: no shortcut
};

/// The nearest boundary point of an outline and the signed distance to it.
struct OutlineDistance {
  double distance = 0;             ///< m, negative inside the region
  Vec2 normal = Vec2::UnitX();     ///< unit gradient of the signed distance: out of the region
  Vec2 closest = Vec2::Zero();     ///< m, nearest boundary point
};

/// A closed outline: edges end to end, counter-clockwise, possibly with a uniform outward offset (the ellipse's
/// parallel curve: distance = distance to the edges - offset, exact while the offset stays above minus the
/// smallest radius of curvature). Immutable, cheap to query, no allocation per query.
class Outline {
 public:
  /// Edges end to end (edge i's end is edge i+1's start, to 1e-9 of the size), region on their left.
  /// Throws ShapeError on an open or empty chain or a bad arc.
  explicit Outline(std::vector<Edge> edges, double offset = 0);
  /// A polygon, vertices counter-clockwise, convex or not (simple).
  static Outline polygon(const std::vector<Vec2>& vertices);
  /// A section's exact outline in its own (centred) frame: a circle as one arc, an ellipse as one elliptical
  /// arc with the section's offset, a D as its flat side, straight sides and arc, a polygon as its edges.
  static Outline from_section(const Section& section);

  /// The outline mirrored about the x axis (y -> -y; order reversed to stay counter-clockwise), then shifted.
  Outline mirrored_y(const Vec2& shift) const;

  /// Exact signed distance and normal. Segments and circular arcs in closed form; elliptical arcs by a
  /// safeguarded Newton iteration on the foot point's parameter (bracketed, so it cannot diverge).
  OutlineDistance distance(const Vec2& p) const;
  /// Signed distance only.
  double signed_distance(const Vec2& p) const { return distance(p).distance; }

  /// Points on the level set {signed distance = level} (level >= 0: the outline grown by level), at most
  /// `spacing` (m) apart along curved edges and `straight_spacing` along straight ones, with every corner; round a
  /// convex corner of a grown outline, points on its arc. Setup only (allocates).
  std::vector<Vec2> level_points(double level, double spacing, double straight_spacing) const;

  const std::vector<Edge>& edges() const { return edges_; }
  double offset() const { return offset_; }
  /// Vertices where the tangent turns (edge junctions that are not smooth), with the interior angle (rad) of
  /// the region there: > pi at a reflex corner (a convex edge of the material round a hole).
  struct Corner {
    Vec2 point;
    double interior_angle;
    Vec2 normal_in, normal_out;  ///< unit outward normals of the edges arriving at and leaving the corner
  };
  const std::vector<Corner>& corners() const { return corners_; }
  /// Radius (m) of a circle about the origin containing the outline (offset included).
  double bounding_radius() const { return bounding_radius_; }
  /// The region is convex (no reflex corner, every arc counter-clockwise): its signed distance is then a convex
  /// function of the point (the contact engine's chord bounds rely on it).
  bool convex() const { return convex_; }

 private:
  OutlineDistance polygon_distance(const Vec2& p) const;

  std::vector<Edge> edges_;
  std::vector<EdgeEnds> ends_;  // per edge
  // Fast paths: one full circle; every edge a segment (no per-edge dispatch).
  bool circle_ = false, polygon_ = false;
  bool convex_ = false;
  std::vector<Vec2> pseudo_normals_;  // at edge i's start: the sum of the unit normals meeting there
  std::vector<Corner> corners_;
  double offset_ = 0;
  double bounding_radius_ = 0;
};

/// Distance (m) from p to the ellipse x^2/a^2 + y^2/b^2 = 1 (a, b > 0), with its foot point; exact to rounding.
/// Safeguarded Newton on the foot point's Lagrange parameter (Eberly's formulation), at most 64 iterations.
double ellipse_foot(double a, double b, const Vec2& p, Vec2* foot);

}  // namespace armmon::sim::contact
