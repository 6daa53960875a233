// SPDX-License-Identifier: Apache-2.0
#include "sim/collision_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <Eigen/Geometry>
#include "sim/geometry_support.h"
#include "sim/polygon_clip.h"

namespace armmon::sim {
namespace {

using Vec3 = Eigen::Vector3d;
const double kSqrt2 = std::sqrt(2.0);

void require_finite(const char* name, double value) {
  if (!std::isfinite(value)) fail(std::string(name) + " must be finite (got " + num(value) + ")");
}

btVector3 bt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// The outline of `s` placed in the frame of `reference` (both offsets of one spec): s.outline() is
// centred on s's own centroid, which moves a little under mitered offsets of asymmetric polygons.
std::vector<Vec2> outline_in(const Section& s, const Section& reference, int segments) {
  std::vector<Vec2> out = s.outline(segments);
  const Vec2 shift = s.centroid_offset() - reference.centroid_offset();
  for (Vec2& p : out) p += shift;
  return out;
}

// A convex solid as half-spaces normal.x <= offset (unit normals).
struct HalfSpace {
  Vec3 normal;
  double offset;
};

// Vertices of the solid with every face moved inward by `inset`: with a hull margin of `inset` added
// back, the effective surface is the nominal one (corners and edges rounded by the margin).
std::vector<Vec3> inset_vertices(const std::vector<HalfSpace>& faces, double inset, double size) {
  std::vector<Vec3> out;
  const std::size_t n = faces.size();
  const double tolerance = 1e-10 * size;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        const Vec3 &a = faces[i].normal, &b = faces[j].normal, &c = faces[k].normal;
        const double det = a.dot(b.cross(c));
        if (std::abs(det) < 1e-9) continue;
        const Vec3 x = ((faces[i].offset - inset) * b.cross(c) + (faces[j].offset - inset) * c.cross(a) +
                        (faces[k].offset - inset) * a.cross(b)) /
                       det;
        bool inside = true;
        for (const HalfSpace& f : faces) inside = inside && f.normal.dot(x) <= f.offset - inset + tolerance;
        if (!inside) continue;
        bool seen = false;
        for (const Vec3& y : out) seen = seen || (x - y).norm() <= tolerance * 10;
        if (!seen) out.push_back(x);
      }
  return out;
}

btConvexHullShape* make_hull(const std::vector<Vec3>& points, double margin, ShapeStore& store) {
  auto* hull = store.make<btConvexHullShape>();
  for (const Vec3& p : points) hull->addPoint(bt(p), false);
  // The margin first: the cached bounding box includes the margin it was computed with (Bullet's default is 4 cm,
  // which made the broad phase test every hull piece against the peg).
  hull->setMargin(margin);
  hull->recalcLocalAabb();
  return hull;
}

btBoxShape* make_box(const Vec3& half_extents, double margin, ShapeStore& store) {
  // The box keeps its margin inside half_extents: the nominal faces are the effective ones.
  if (half_extents.minCoeff() <= 2 * margin)
    fail("margin (" + num(margin) + " m) is too large for a block piece " + num(2 * half_extents.minCoeff()) + " m thick");
  auto* box = store.make<btBoxShape>(bt(half_extents));
  box->setMargin(margin);
  return box;
}

// A ring of points (m) at height z in P.
void add_ring(const std::vector<Vec2>& ring, double z, std::vector<Vec3>* points) {
  for (const Vec2& p : ring) points->emplace_back(p.x(), p.y(), z);
}

void check_margin(double margin) {
  if (!std::isfinite(margin) || margin <= 0) fail("margin must be positive and finite (got " + num(margin) + " m)");
}

// ---- the block's layout ------------------------------------------------------------------------

// A box of the block in K: centre, axes (columns) and half extents (m).
struct BoxPiece {
  Vec3 centre;
  Eigen::Matrix3d axes;
  Vec3 half_extents;
};

// What build_block_shape makes, computed once so validate() can check that it fits.
struct BlockPlan {
  std::vector<Vec2> inner;   // the hole's outline in K
  std::vector<Vec2> outer;   // the chamfer's top outline in K (= inner when there is no chamfer)
  double core_half = 0;      // half side of the central square filled by per-edge pieces
  std::vector<BoxPiece> boxes;
};

// Per edge of `outline`: a box outside the edge's line, covering the part of the square [-a, a]^2
// between the vertex bisectors at the edge's ends (the sectors tile the square outside the polygon,
// so the boxes close every corner; being outside the line, none enters the convex hole).
void plan_edge_boxes(const std::vector<Vec2>& outline, double a, double z_low, double z_high,
                     std::vector<BoxPiece>* boxes) {
  const std::size_t n = outline.size();
  const std::vector<Vec2> square = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& v0 = outline[i];
    const Vec2& v1 = outline[(i + 1) % n];
    const Vec2 t_prev = (v0 - outline[(i + n - 1) % n]).normalized();
    const Vec2 t = (v1 - v0).normalized();
    const Vec2 t_next = (outline[(i + 2) % n] - v1).normalized();
    const Vec2 normal(t.y(), -t.x());
    const double h = normal.dot(v0);
    std::vector<Vec2> region = clip_half_plane(square, -normal, -h);
    region = clip_half_plane(region, -(t_prev + t), -(t_prev + t).dot(v0));
    region = clip_half_plane(region, t + t_next, (t + t_next).dot(v1));
    if (region.empty()) continue;
    double n_max = h, t_min = INFINITY, t_max = -INFINITY;
    for (const Vec2& p : region) {
      n_max = std::max(n_max, normal.dot(p));
      t_min = std::min(t_min, t.dot(p));
      t_max = std::max(t_max, t.dot(p));
    }
    BoxPiece box;
    const Vec2 centre = normal * (h + n_max) / 2 + t * (t_min + t_max) / 2;
    box.centre = {centre.x(), centre.y(), (z_low + z_high) / 2};
    box.axes << normal.x(), t.x(), 0, normal.y(), t.y(), 0, 0, 0, 1;  // right-handed: normal x t = +z
    box.half_extents = {(n_max - h) / 2, (t_max - t_min) / 2, (z_high - z_low) / 2};
    boxes->push_back(box);
  }
}

double max_abs_coordinate(const std::vector<Vec2>& outline) {
  double m = 0;
  for (const Vec2& p : outline) m = std::max(m, p.cwiseAbs().maxCoeff());
  return m;
}

// Validates the hole's own parameters and lays out its boxes; throws ShapeError.
BlockPlan plan_block(const HoleGeometry& g) {
  const Section& peg = g.peg_section;
  require_finite("hole.clearance", g.clearance);
  if (g.clearance < 0) fail("hole.clearance must not be negative (got " + num(g.clearance) + " m)");
  if (g.clearance >= peg.inscribed_radius())
    fail("hole.clearance (" + num(g.clearance) + " m) must be below the peg section's inscribed radius (" +
         num(peg.inscribed_radius()) + " m)");
  require_finite("hole.block_height", g.block_height);
  if (g.block_height <= 0) fail("hole.block_height must be positive (got " + num(g.block_height) + " m)");
  require_finite("hole.depth", g.depth);
  if (g.depth <= 0 || g.depth >= g.block_height)
    fail("hole.depth (" + num(g.depth) + " m) must be positive and below hole.block_height (" + num(g.block_height) + " m)");
  require_finite("hole.chamfer", g.chamfer);
  if (g.chamfer < 0 || g.chamfer >= g.depth)
    fail("hole.chamfer (" + num(g.chamfer) + " m) must be non-negative and below hole.depth (" + num(g.depth) + " m)");
  require_finite("hole.block_half_width", g.block_half_width);
  if (g.block_half_width <= 0) fail("hole.block_half_width must be positive (got " + num(g.block_half_width) + " m)");

  BlockPlan plan;
  const Section hole = peg.offset(g.clearance);
  const int segments = hole.is_circle() ? kRoundHoleSegments : hole.is_d() ? kDSegments : kEllipseSegments;
  // The outline in the peg section's frame, then seen from above: in the insertion pose X_KP = Rx(pi),
  // P's (x, y) is K's (x, -y); mirroring reverses the order, which is put back to counter-clockwise.
  const std::vector<Vec2> in_P = hole.circumscribed_outline(segments);
  const Vec2 shift = hole.centroid_offset() - peg.centroid_offset();
  const std::size_t n = in_P.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = in_P[(n - i) % n] + shift;
    plan.inner.emplace_back(p.x(), -p.y());
  }
  plan.outer = plan.inner;
  if (g.chamfer > 0) {
    // Offsetting the polygon (not the curve) keeps each chamfer face planar, its corners on the bisectors.
    const Section top = Section::make(Polygon{plan.inner}).offset(g.chamfer);
    plan.outer = top.outline();
    for (Vec2& p : plan.outer) p += top.centroid_offset();  // the spec's coordinates are K's
  }
  const double reach = max_abs_coordinate(plan.outer);
  if (reach >= g.block_half_width)
    fail(std::string(g.chamfer > 0 ? "hole.chamfer" : "hole.block_half_width") + ": the hole's top outline reaches " +
         num(reach) + " m from the axis, outside the block (hole.block_half_width " + num(g.block_half_width) + " m)");
  // A wall of at least 5 mm (or half what is left) round the chamfer before the outer frame.
  plan.core_half = reach + std::min(5e-3, (g.block_half_width - reach) / 2);
  const double top_of_wall = g.chamfer > 0 ? -g.chamfer : 0;
  // The per-edge boxes fit round a convex hole only; a non-convex one is the exact engine's (build_block_shape says so).
  if (!hole.convex()) return plan;
  plan_edge_boxes(plan.inner, plan.core_half, -g.depth, top_of_wall, &plan.boxes);
  if (g.chamfer > 0) plan_edge_boxes(plan.outer, plan.core_half, -g.chamfer, 0, &plan.boxes);
  for (const BoxPiece& b : plan.boxes)
    for (int corner = 0; corner < 4; ++corner) {
      const Vec3 local((corner & 1 ? 1 : -1) * b.half_extents.x(), (corner & 2 ? 1 : -1) * b.half_extents.y(), 0);
      const Vec3 p = b.centre + b.axes * local;
      if (std::max(std::abs(p.x()), std::abs(p.y())) > g.block_half_width * (1 + 1e-12))
        fail("hole.block_half_width (" + num(g.block_half_width) + " m) is too small: a wall piece round the hole sticks out");
    }
  return plan;
}

// The 45° chamfer wedge of edge i, between the hole outline at z = -chamfer and the top outline at
// z = -chamfer and 0, cut at the vertex bisectors (on which both outlines' vertices lie).
std::vector<HalfSpace> wedge_faces(const BlockPlan& plan, std::size_t i, double chamfer) {
  const auto& v = plan.inner;
  const std::size_t n = v.size();
  const Vec2 t_prev = (v[i] - v[(i + n - 1) % n]).normalized();
  const Vec2 t = (v[(i + 1) % n] - v[i]).normalized();
  const Vec2 t_next = (v[(i + 2) % n] - v[(i + 1) % n]).normalized();
  const Vec2 normal(t.y(), -t.x());
  const double h = normal.dot(v[i]);
  const Vec2 start = (t_prev + t).normalized(), end = (t + t_next).normalized();
  return {
      {{0, 0, -1}, chamfer},                                                          // bottom, z >= -chamfer
      {{normal.x(), normal.y(), 0}, h + chamfer},                                     // against the top-outline box
      {Vec3(-normal.x(), -normal.y(), 1) / kSqrt2, -(h + chamfer) / kSqrt2},          // the chamfer face
      {{-start.x(), -start.y(), 0}, -start.dot(v[i])},                                // bisector at v[i]
      {{end.x(), end.y(), 0}, end.dot(v[(i + 1) % n])},                               // bisector at v[i+1]
  };
}

// ---- the peg's mass properties -------------------------------------------------------------------

// Integrals over the peg of 1, x, y, z, x^2, y^2, z^2, xy, xz, yz (P frame, unit density).
struct VolumeMoments {
  double v = 0, x = 0, y = 0, z = 0, xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
};

// A slice's area moments about P's axis (m^2, m^3, m^4).
struct SliceMoments {
  double a, x, y, xx, yy, xy;
};
SliceMoments slice(const Section& s, const Section& reference) {
  const AreaMoments m = s.area_moments();
  const Vec2 c = s.centroid_offset() - reference.centroid_offset();
  return {m.area, m.area * c.x(), m.area * c.y(), m.xx + m.area * c.x() * c.x(), m.yy + m.area * c.y() * c.y(),
          m.xy + m.area * c.x() * c.y()};
}

void accumulate(const SliceMoments& s, double z, double weight, VolumeMoments* m) {
  m->v += weight * s.a;
  m->x += weight * s.x;
  m->y += weight * s.y;
  m->z += weight * s.a * z;
  m->xx += weight * s.xx;
  m->yy += weight * s.yy;
  m->zz += weight * s.a * z * z;
  m->xy += weight * s.xy;
  m->xz += weight * s.x * z;
  m->yz += weight * s.y * z;
}

VolumeMoments peg_moments(const PegGeometry& peg) {
  validate(peg);
  const double L = peg.length, c = peg.tip_chamfer;
  VolumeMoments m;
  // The straight part, z in [-L, -c]: a constant slice; integrate z and z^2 exactly.
  const SliceMoments base = slice(peg.section, peg.section);
  const double z1 = -c, z0 = -L;
  const double h = z1 - z0, mean_z = (z0 + z1) / 2, mean_zz = (z1 * z1 + z1 * z0 + z0 * z0) / 3;
  m.v = h * base.a;
  m.x = h * base.x;
  m.y = h * base.y;
  m.z = h * base.a * mean_z;
  m.xx = h * base.xx;
  m.yy = h * base.yy;
  m.zz = h * base.a * mean_zz;
  m.xy = h * base.xy;
  m.xz = h * base.x * mean_z;
  m.yz = h * base.y * mean_z;
  if (c > 0) {
    // The chamfer, z in [-c, 0], slice shrunk by z + c: 5-point Gauss-Legendre, exact to degree 9 (the
    // slice moments are polynomials in the shrink for polygons, circles and Ds).
    static const std::array<double, 5> nodes = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                                0.9061798459386640};
    static const std::array<double, 5> weights = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                                  0.2369268850561891, 0.2369268850561891};
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const double z = -c / 2 + nodes[k] * c / 2;
      accumulate(slice(peg.section.offset(-(z + c)), peg.section), z, weights[k] * c / 2, &m);
    }
  }
  return m;
}

}  // namespace

void validate(const PegGeometry& peg) {
  require_finite("peg.length", peg.length);
  require_finite("peg.tip_chamfer", peg.tip_chamfer);
  if (peg.tip_chamfer < 0) fail("peg.tip_chamfer must not be negative (got " + num(peg.tip_chamfer) + " m)");
  if (peg.length <= peg.tip_chamfer)
    fail("peg.length (" + num(peg.length) + " m) must exceed peg.tip_chamfer (" + num(peg.tip_chamfer) + " m)");
  const double r = peg.section.inscribed_radius();
  if (peg.tip_chamfer >= r)
    fail("peg.tip_chamfer (" + num(peg.tip_chamfer) + " m) must be below the section's inscribed radius (" + num(r) + " m)");
  try {
    (void)peg.section.offset(-peg.tip_chamfer);
  } catch (const ShapeError& e) {
    fail(std::string("peg.tip_chamfer (") + num(peg.tip_chamfer) + " m) is too large for the section: " + e.what());
  }
}

void validate(const HoleGeometry& hole) { (void)plan_block(hole); }

std::vector<Eigen::Vector2d> hole_outline_K(const HoleGeometry& hole) { return plan_block(hole).inner; }

btCompoundShape* build_peg_shape(const PegGeometry& peg, const btTransform& X_BP, double margin, ShapeStore& store) {
  validate(peg);
  check_margin(margin);
  const Section& section = peg.section;
  const double L = peg.length, c = peg.tip_chamfer, m = margin;
  if (m > section.inscribed_radius() / 10)
    fail("margin (" + num(m) + " m) must be at most a tenth of the peg's inscribed radius");
  if (c > 0 && m > c / 4) fail("margin (" + num(m) + " m) must be at most a quarter of peg.tip_chamfer (" + num(c) + " m)");
  // Moving a 45° chamfer face and its vertical neighbour in by m moves their common edge down by k.
  const double k = m * (kSqrt2 - 1);
  const double tip_shrink = c > 0 ? c + k : m;  // the tip face's outline, z = -m
  Section tip = section;
  try {
    tip = section.offset(-tip_shrink);
  } catch (const ShapeError& e) {
    fail(std::string("peg.tip_chamfer (") + num(c) + " m) leaves no tip face with margin " + num(m) + " m: " + e.what());
  }
  auto* compound = store.make<btCompoundShape>(true, 2);
  compound->setMargin(m);
  std::vector<Vec3> points;
  if (section.is_circle()) {
    // The straight part is an exact cylinder; only the chamfer frustum is a hull.
    const double r = section.inscribed_radius();
    auto* cylinder = store.make<btCylinderShapeZ>(btVector3(r, r, (L - c) / 2));
    cylinder->setMargin(m);
    compound->addChildShape(X_BP * btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -(L + c) / 2)), cylinder);
    if (c > 0) {
      add_ring(section.offset(-m).outline(kRoundPegChamferSegments), -c - k, &points);
      add_ring(tip.outline(kRoundPegChamferSegments), -m, &points);
    }
  } else {
    const int segments = section.is_d() ? kDSegments : kEllipseSegments;  // polygons ignore it
    const std::vector<Vec2> side = outline_in(section.offset(-m), section, segments);
    add_ring(side, -L + m, &points);
    if (c > 0) add_ring(side, -c - k, &points);
    add_ring(outline_in(tip, section, segments), -m, &points);
  }
  if (!points.empty()) compound->addChildShape(X_BP, make_hull(points, m, store));
  return compound;
}

btCompoundShape* build_block_shape(const HoleGeometry& hole, double margin, ShapeStore& store) {
  const BlockPlan plan = plan_block(hole);
  if (!hole.peg_section.convex())
    fail("contact: a non-convex peg needs --contact exact (the hull backend's block is convex pieces round a convex "
         "hole, its peg one convex hull)");
  check_margin(margin);
  if (margin > hole.clearance / 10)
    fail("margin (" + num(margin) + " m) must be at most a tenth of hole.clearance (" + num(hole.clearance) + " m)");
  if (hole.chamfer > 0 && margin > hole.chamfer / 4)
    fail("margin (" + num(margin) + " m) must be at most a quarter of hole.chamfer (" + num(hole.chamfer) + " m)");
  const double w = hole.block_half_width, H = hole.block_height, depth = hole.depth, a = plan.core_half;
  std::vector<BoxPiece> boxes = plan.boxes;
  // The slab under the hole, across the whole block.
  boxes.push_back({{0, 0, -(H + depth) / 2}, Eigen::Matrix3d::Identity(), {w, w, (H - depth) / 2}});
  if (a < w) {
    // The frame between the central square and the outer faces, from the top face down to the slab.
    const double z = -depth / 2, hz = depth / 2, strip = (w - a) / 2;
    boxes.push_back({{0, a + strip, z}, Eigen::Matrix3d::Identity(), {w, strip, hz}});
    boxes.push_back({{0, -a - strip, z}, Eigen::Matrix3d::Identity(), {w, strip, hz}});
    boxes.push_back({{a + strip, 0, z}, Eigen::Matrix3d::Identity(), {strip, a, hz}});
    boxes.push_back({{-a - strip, 0, z}, Eigen::Matrix3d::Identity(), {strip, a, hz}});
  }
  const std::size_t wedges = hole.chamfer > 0 ? plan.inner.size() : 0;
  auto* compound = store.make<btCompoundShape>(true, static_cast<int>(boxes.size() + wedges));
  compound->setMargin(margin);
  for (const BoxPiece& b : boxes) {
    const Eigen::Matrix3d& r = b.axes;
    const btMatrix3x3 basis(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
    compound->addChildShape(btTransform(basis, bt(b.centre)), make_box(b.half_extents, margin, store));
  }
  btTransform identity;
  identity.setIdentity();
  for (std::size_t i = 0; i < wedges; ++i) {
    const std::vector<Vec3> points = inset_vertices(wedge_faces(plan, i, hole.chamfer), margin, w);
    if (points.size() < 4) fail("margin (" + num(margin) + " m) is too large for the chamfer wedges");
    compound->addChildShape(identity, make_hull(points, margin, store));
  }
  return compound;
}

Pose aligned_peg_pose_K(double tip_z) {
  Pose X_KP = Pose::Identity();
  X_KP.rotate(Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()));
  X_KP.pretranslate(Eigen::Vector3d(0, 0, tip_z));
  return X_KP;
}

Eigen::Vector3d peg_centroid_P(const PegGeometry& peg) {
  const VolumeMoments m = peg_moments(peg);
  return Vec3(m.x, m.y, m.z) / m.v;
}

double peg_volume(const PegGeometry& peg) { return peg_moments(peg).v; }

Eigen::Matrix3d peg_inertia_about_centroid(const PegGeometry& peg, double mass) {
  if (!std::isfinite(mass) || mass <= 0) fail("mass must be positive and finite (got " + num(mass) + " kg)");
  const VolumeMoments m = peg_moments(peg);
  const double rho = mass / m.v;
  const Vec3 c = Vec3(m.x, m.y, m.z) / m.v;
  // Second moments about the centroid: the parallel-axis theorem on each integral.
  const double xx = rho * m.xx - mass * c.x() * c.x(), yy = rho * m.yy - mass * c.y() * c.y();
  const double zz = rho * m.zz - mass * c.z() * c.z();
  const double xy = rho * m.xy - mass * c.x() * c.y(), xz = rho * m.xz - mass * c.x() * c.z();
  const double yz = rho * m.yz - mass * c.y() * c.z();
  Eigen::Matrix3d inertia;
  inertia << yy + zz, -xy, -xz, -xy, xx + zz, -yz, -xz, -yz, xx + yy;
  return inertia;
}

}  // namespace armmon::sim
