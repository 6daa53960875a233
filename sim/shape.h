// SPDX-License-Identifier: Apache-2.0
// Peg and hole cross-sections: a shape description, validated once, as a 2-D section (convex, or a simple
// non-convex polygon).
// SI units (m, rad). A section lives in its own 2-D frame: x, y in the plane perpendicular to the peg axis,
// origin at the section's area centroid.
#pragma once

#include <variant>
#include <vector>

#include <Eigen/Core>

#include "sim/error.h"

namespace armmon::sim {

/// A circle of the given diameter (m), centred on the origin.
struct Circle {
  double diameter;
};
/// An ellipse with full axes (m), the major one along x, centred on the origin. major >= minor > 0.
struct Ellipse {
  double major, minor;
};
/// A rectangle (m), width along x, centred on the origin.
struct Rectangle {
  double width, height;
};
/// A regular polygon centred on the origin with a vertex on +x; circumscribed_diameter in m.
struct RegularPolygon {
  int sides;
  double circumscribed_diameter;
};
/// A simple polygon (convex or not: an L, a cross, a star), vertices counter-clockwise (m), at most
/// kMaxPolygonVertices of them, in any position: the section is re-centred on its area centroid.
struct Polygon {
  std::vector<Eigen::Vector2d> vertices;
};
/// A D (m): a half disc of diameter `width` standing on a rectangle width x (height - width/2). The flat side
/// lies along -y, the arc on top (+y); the bounding box, width along x and height along y, is centred on the
/// origin, so the arc's centre is at (0, height/2 - width/2). height >= width/2 (equal: a half disc). The
/// section is re-centred on its area centroid, which lies on the y axis below the box's centre.
struct DShape {
  double width, height;
};
using ShapeSpec = std::variant<Circle, Ellipse, Rectangle, RegularPolygon, Polygon, DShape>;

/// Bound on polygon vertex counts (the inscribed-circle search is cubic in it).
inline constexpr int kMaxPolygonVertices = 512;

/// Thrown for bad input; what() names the parameter and the reason, e.g. "polygon: edges 2 and 5 cross". Vertex numbers are indices into Polygon::vertices (from 0). Its key is always bad-shape.
class ShapeError : public Error {
 public:
  explicit ShapeError(const std::string& message) : Error("bad-shape", message) {}
};

/// Second moments of area of a section about its centroid, in its frame (m^4), with its area (m^2).
struct AreaMoments {
  double area = 0;
  double xx = 0;  ///< integral of x^2 dA
  double yy = 0;  ///< integral of y^2 dA
  double xy = 0;  ///< integral of x*y dA
};

/// A corner of a section's boundary: a point where its tangent turns through a finite angle.
struct Corner {
  Eigen::Vector2d point;  ///< in the section's (centred) frame, m
  double interior_angle;  ///< rad, in (0, 2 pi): above pi at a re-entrant (reflex) corner of a non-convex polygon
  int vertex;             ///< its index in Section::outline()
};

/// A validated cross-section (convex, or a simple non-convex polygon), re-centred so its area centroid is the origin. Immutable; every
/// instance is valid (there is no empty section), so it has no default constructor.
///
/// A section is the shape of spec() grown outward by offset_distance(): make() gives offset 0, offset()
/// adds to it. Circles, ellipses and their offsets are smooth; a D is held by its arc (radius, centre) and
/// the length of its straight sides; everything else is a polygon held by its exact vertices.
class Section {
 public:
  /// Validates spec; throws ShapeError for a non-positive or non-finite size, sides < 3, minor > major,
  /// a D with height < width/2, or a polygon that has < 3 vertices or is clockwise, self-intersecting
  /// ("polygon: edges 2 and 5 cross", edge i running from vertex i to i + 1; touching counts) or degenerate
  /// (collinear or repeated vertices, zero area).
  static Section make(const ShapeSpec& spec);

  /// The description this section came from, as given: not re-centred and not offset.
  const ShapeSpec& spec() const { return spec_; }
  /// How far (m) this section lies outside spec()'s shape: 0 from make(), the sum of offset() distances
  /// after. For polygons each edge line lies this far outside the spec's; for circles the radius grew by it.
  double offset_distance() const { return offset_; }
  /// Where this section's centroid lies in spec()'s coordinates (m). Zero for everything but Polygon
  /// and DShape specs (and their offsets: a mitered offset of an asymmetric polygon moves its centroid
  /// slightly; a D's arc centre stays put while its flat side moves, so its centroid moves along y).
  Eigen::Vector2d centroid_offset() const { return centroid_; }

  /// True for circles, ellipses and their offsets: no corners. (A D has two corners: not smooth.)
  bool smooth() const { return kind_ == Kind::kCircle || kind_ == Kind::kEllipse; }
  /// True for a circle (or an ellipse with equal axes) and its offsets.
  bool is_circle() const { return kind_ == Kind::kCircle; }
  /// True for a D (DShape) and its offsets: straight sides and a circular arc.
  bool is_d() const { return kind_ == Kind::kD; }
  /// False for a polygon with a re-entrant corner (interior angle above pi); true for everything else.
  bool convex() const { return convex_; }

  /// The boundary, counter-clockwise, in this section's (centred) frame (m). Polygons: their exact
  /// vertices, curve_segments ignored. Smooth sections: curve_segments points on the true curve, the
  /// first on +x (the chords lie inside the curve). A D: the two ends of its flat side (vertices 0 and 1,
  /// left then right), then its arc from the right side's top to the left's, sampled as a circle of
  /// curve_segments would be (ceil(curve_segments / 2) chords, inside the arc); when the straight sides
  /// have zero length (a half disc) the arc's ends are the corners and are not repeated. Throws
  /// ShapeError if curve_segments < 3.
  std::vector<Eigen::Vector2d> outline(int curve_segments = 64) const;
  /// Like outline() but for smooth sections a polygon whose edges are tangent to the true curve (so it
  /// contains the section), with a vertex on +x. A D: its two corners exact, its arc replaced by
  /// ceil(curve_segments / 2) - 1 tangent edges between the side lines (which are tangent to the arc
  /// too); every edge touches the D. Polygons: their exact vertices.
  std::vector<Eigen::Vector2d> circumscribed_outline(int curve_segments = 64) const;
  /// The convex hull of outline(curve_segments), counter-clockwise: outline() itself for convex sections; for a
  /// non-convex polygon the hull's vertices, each one of the section's (convex) corners.
  std::vector<Eigen::Vector2d> hull_outline(int curve_segments = 64) const;
  /// The boundary's corners, counter-clockwise: every vertex of a polygon (re-entrant ones included); the two ends of a D's flat side
  /// (pi/2 each: the straight sides meet the arc tangentially, so only these two are corners); none for
  /// smooth sections.
  std::vector<Corner> corners() const;
  /// The smallest radius of curvature (m) of the boundary's curved parts: a circle's radius, an ellipse's
  /// minor^2/(2*major) plus the offset (at the ends of its major axis), a D's arc radius; infinity for
  /// polygons (straight edges; their corners have radius 0, see corners()).
  double min_curvature_radius() const;

  /// The section grown outward by distance (m; negative shrinks). Polygons keep sharp (mitered) corners,
  /// each edge line moved by distance (at a re-entrant corner that is the exact grown outline's corner); a
  /// circle's diameter grows by 2*distance; an ellipse becomes its true parallel curve (still smooth); a D's
  /// arc radius grows by distance about the same centre, its flat side and straight sides move out by
  /// distance and its corners stay mitered (still a D, width + 2d, height + 2d). The result is re-centred
  /// (see centroid_offset()). Throws ShapeError when the offset removes an edge (for a D: its straight sides,
  /// which are height - width/2 long), makes a polygon cross itself (a U grown until its slot closes),
  /// empties the circle, or reaches an ellipse's smallest radius of curvature minor^2/(2*major) (the
  /// parallel curve would grow cusps).
  Section offset(double distance) const;

  /// Radius (m) of the largest circle inside the section (its centre need not be the centroid). Non-convex
  /// polygons: found among the points equidistant from three edge lines or re-entrant corners (see shape.cc).
  double inscribed_radius() const;
  /// Largest distance (m) from the centroid to the boundary: the smallest circle about the centroid
  /// holding the section (for asymmetric polygons it can exceed the smallest enclosing circle).
  double circumradius() const;
  /// Area (m^2).
  double area() const;
  /// Second moments of area about the centroid (m^4).
  AreaMoments area_moments() const;
  /// Smallest caliper width (m): the narrowest slot the section passes through (a non-convex polygon's is its
  /// convex hull's).
  double min_width() const;
  /// Smallest rotation (rad) about the centroid mapping the section onto itself: 0 for a circle
  /// (continuous symmetry), pi for an ellipse or rectangle, pi/2 for a square, 2*pi/n for a regular
  /// n-gon, computed for polygons (to 1e-6 of their size); 2*pi when there is none (a D: it has only a
  /// mirror symmetry, about its y axis).
  double symmetry_angle() const;
  /// True when p (m, section frame) lies inside or within tolerance (m) outside the boundary.
  bool contains(const Eigen::Vector2d& p, double tolerance = 0) const;
  /// Signed Euclidean distance (m) from p (section frame) to the boundary, negative inside.
  double boundary_distance(const Eigen::Vector2d& p) const;

 private:
  enum class Kind { kCircle, kEllipse, kPolygon, kD };
  Section() = default;
  void place_d();  // D: centroid_ and arc_centre_ from spec_, radius_ and straight_

  ShapeSpec spec_;
  Kind kind_ = Kind::kPolygon;
  Eigen::Vector2d centroid_ = Eigen::Vector2d::Zero();
  double offset_ = 0;
  double radius_ = 0;                         // circle, D's arc: actual radius (m)
  double semi_major_ = 0, semi_minor_ = 0;    // ellipse: spec's semi-axes (m); the curve is offset_ outside
  double straight_ = 0;                       // D: length of its straight sides (m), >= 0
  Eigen::Vector2d arc_centre_ = Eigen::Vector2d::Zero();  // D: the arc's centre in this (centred) frame (m)
  bool convex_ = true;                        // polygon: no re-entrant corner
  std::vector<Eigen::Vector2d> vertices_;     // polygon: centred, counter-clockwise (m)
};

}  // namespace armmon::sim
