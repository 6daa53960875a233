// SPDX-License-Identifier: Apache-2.0
// The contact engine's distances (sim/contact): outlines of every kind against analytic values and brute force,
// the hole's chamfer, wall, bottom and top, the peg's faces, normals as gradients; the engine's temporal culling.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>

#include "sim/contact/extruded_hole.h"
#include "sim/contact/outline.h"
#include "sim/contact/peg_distance.h"
#include "sim/contact/peg_hole_contact.h"
#include "sim/shape.h"

using namespace armmon::sim;
using namespace armmon::sim::contact;

namespace {

constexpr double kTol = 1e-12;  // m: exact to rounding

// Brute force: the nearest of dense samples of each edge, then a ternary search between its neighbours (the
// distance is unimodal that close to a foot point), so small distances are not swamped by the sampling.
double brute_distance(const Outline& outline, const Vec2& p, int samples_per_edge = 4000) {
  double best = INFINITY;
  for (const Edge& e : outline.edges()) {
    const bool segment = e.kind == Edge::Kind::kSegment;
    auto at = [&](double u) -> Vec2 { return segment ? e.point(u) : e.point(e.start + u * e.sweep); };
    int k_best = 0;
    double d_best = INFINITY;
    for (int k = 0; k <= samples_per_edge; ++k) {
      const double d = (p - at(static_cast<double>(k) / samples_per_edge)).norm();
      if (d < d_best) {
        d_best = d;
        k_best = k;
      }
    }
    double lo = std::max(0, k_best - 1) / static_cast<double>(samples_per_edge);
    double hi = std::min(samples_per_edge, k_best + 1) / static_cast<double>(samples_per_edge);
    for (int i = 0; i < 200; ++i) {
      const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
      ((p - at(m1)).norm() < (p - at(m2)).norm() ? hi : lo) = (p - at(m1)).norm() < (p - at(m2)).norm() ? m2 : m1;
    }
    best = std::min({best, d_best, (p - at(0.5 * (lo + hi))).norm()});
  }
  return best;
}

// The normal is the distance's gradient: central differences agree.
void check_gradient_2d(const Outline& outline, const Vec2& p) {
  const double h = 1e-7;
  const Vec2 g((outline.signed_distance(p + Vec2(h, 0)) - outline.signed_distance(p - Vec2(h, 0))) / (2 * h),
               (outline.signed_distance(p + Vec2(0, h)) - outline.signed_distance(p - Vec2(0, h))) / (2 * h));
  INFO("at " << p.transpose() << " gradient " << g.transpose() << " normal " << outline.distance(p).normal.transpose());
  CHECK((g - outline.distance(p).normal).norm() < 1e-5);
}

}  // namespace

TEST_CASE("outline: a circle's signed distance and normal are exact", "[quick][contact]") {
  const Outline circle = Outline::from_section(Section::make(Circle{0.025}));
  for (const Vec2& p : {Vec2(0.02, 0), Vec2(0.001, 0.002), Vec2(-0.03, 0.01), Vec2(0, -0.0125)}) {
    const OutlineDistance d = circle.distance(p);
    CHECK(d.distance == Approx(p.norm() - 0.0125).margin(kTol));
    CHECK((d.normal - p.normalized()).norm() < 1e-12);
    CHECK((d.closest - 0.0125 * p.normalized()).norm() < 1e-12);
  }
}

TEST_CASE("outline: a polygon's distance is the nearest edge's inside and the nearest vertex's off a corner",
          "[quick][contact]") {
  const Outline square = Outline::from_section(Section::make(Rectangle{0.04, 0.04}));
  CHECK(square.signed_distance({0.015, 0.0}) == Approx(-0.005).margin(kTol));
  CHECK(square.signed_distance({0.0, 0.0}) == Approx(-0.02).margin(kTol));
  CHECK(square.signed_distance({0.023, 0.024}) == Approx(std::hypot(0.003, 0.004)).margin(kTol));
  CHECK(square.signed_distance({0.0, -0.021}) == Approx(0.001).margin(kTol));
  CHECK((square.distance({0.0, -0.021}).normal - Vec2(0, -1)).norm() < 1e-12);
  CHECK((square.distance({0.023, 0.024}).normal - Vec2(0.6, 0.8)).norm() < 1e-12);
  const Outline triangle = Outline::from_section(Section::make(RegularPolygon{3, 0.040}));
  CHECK(triangle.signed_distance({0, 0}) == Approx(-0.010).margin(kTol));  // inradius R cos 60° of a 40 mm-circumscribed triangle
}

TEST_CASE("outline: an ellipse's distance matches brute force, on and off the axes, inside and out", "[quick][contact]") {
  const Section ellipse = Section::make(Ellipse{0.050, 0.030});
  const Outline outline = Outline::from_section(ellipse);
  // On the axes: analytic.
  CHECK(outline.signed_distance({0.035, 0}) == Approx(0.010).margin(kTol));
  CHECK(outline.signed_distance({0, -0.020}) == Approx(0.005).margin(kTol));
  CHECK(outline.signed_distance({0, 0}) == Approx(-0.015).margin(kTol));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int i = 0; i < 40; ++i) {
    const Vec2 p(u(rng), u(rng));
    const OutlineDistance d = outline.distance(p);
    // The foot lies on the ellipse, and nothing on it is nearer than the reported distance.
    const Vec2 f = d.closest;
    CHECK(std::abs(f.x() * f.x() / (0.025 * 0.025) + f.y() * f.y() / (0.015 * 0.015) - 1) < 1e-12);
    CHECK(std::abs(d.distance) == Approx(brute_distance(outline, p)).margin(1e-12));
    CHECK(d.distance == Approx(ellipse.boundary_distance(p)).margin(1e-12));
    check_gradient_2d(outline, p);
  }
  // The hole's parallel curve: the ellipse's distance minus the clearance.
  const Outline grown = Outline::from_section(ellipse.offset(0.25e-3));
  CHECK(grown.signed_distance({0.035, 0}) == Approx(0.010 - 0.25e-3).margin(kTol));
}

TEST_CASE("outline: an elliptical arc's distance matches brute force, its ends included", "[quick][contact]") {
  Edge arc;
  arc.kind = Edge::Kind::kEllipticalArc;
  arc.rx = 0.03;
  arc.ry = 0.01;
  arc.start = -0.5;
  arc.sweep = 2.0;
  Edge chord;
  chord.a = arc.end_point();
  chord.b = arc.start_point();
  const Outline cap({arc, chord});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int i = 0; i < 40; ++i) {
    const Vec2 p(u(rng), u(rng));
    CHECK(std::abs(cap.signed_distance(p)) == Approx(brute_distance(cap, p)).margin(1e-12));
  }
}

TEST_CASE("outline: a D's distance agrees with its section's exact one", "[quick][contact]") {
  for (const double grow : {0.0, 0.25e-3}) {
    const Section d = Section::make(DShape{0.040, 0.050}).offset(grow);
    const Outline outline = Outline::from_section(d);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.035, 0.035);
    for (int i = 0; i < 200; ++i) {
      const Vec2 p(u(rng), u(rng));
      CHECK(outline.signed_distance(p) == Approx(d.boundary_distance(p)).margin(1e-12));
    }
    check_gradient_2d(outline, {0.01, 0.03});
  }
}

TEST_CASE("outline: a non-convex L, signs right at its reflex corner", "[quick][contact]") {
  const Outline l = Outline::polygon({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  CHECK(l.signed_distance({0.5, 0.5}) == Approx(-0.5).margin(kTol));
  CHECK(l.signed_distance({1.5, 1.5}) == Approx(0.5).margin(kTol));  // in the notch, equidistant from both walls
  CHECK(l.signed_distance({1.3, 1.4}) == Approx(0.3).margin(kTol));
  CHECK(l.signed_distance({1.2, 1.1}) == Approx(0.1).margin(kTol));
  CHECK(l.signed_distance({1.2, 1.5}) == Approx(0.2).margin(kTol));
  CHECK(l.signed_distance({0.9, 0.9}) == Approx(-std::sqrt(0.02)).margin(kTol));  // inside, nearest the reflex vertex
  CHECK(l.signed_distance({1.5, 0.5}) == Approx(-0.5).margin(kTol));
  REQUIRE(l.corners().size() == 6);
  int reflex = 0;
  for (const auto& c : l.corners()) reflex += c.interior_angle > M_PI;
  CHECK(reflex == 1);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 2.5);
  for (int i = 0; i < 100; ++i) {
    const Vec2 p(u(rng), u(rng));
    CHECK(std::abs(l.signed_distance(p)) == Approx(brute_distance(l, p)).margin(1e-12));
  }
}

TEST_CASE("outline: a circular arc's distance matches brute force round its ends, well inside and well outside",
          "[quick][contact]") {
  // The arc's range is told from the radius's angle to its middle away from its ends and by atan2 near them
  // (EdgeEnds): points on both sides of each end, within micro-radians and further, and of the middle.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(0, 1);
  for (const double sweep : {0.3, 1.0, M_PI / 2, M_PI, 2.0, 4.0, 6.0}) {
    for (const double direction : {1.0, -1.0}) {
      Edge arc;
      arc.kind = Edge::Kind::kCircularArc;
      arc.centre = Vec2(0.002, -0.001);
      arc.rx = arc.ry = 0.02;
      arc.start = 2 * M_PI * unit(rng);
      arc.sweep = direction * sweep;
      Edge chord;
      chord.a = arc.end_point();
      chord.b = arc.start_point();
      // Counter-clockwise round the region: a clockwise arc's cap is traversed the other way.
      const Outline cap = direction > 0 ? Outline({arc, chord}) : Outline({arc, chord}).mirrored_y(Vec2::Zero());
      const Edge& e = cap.edges()[direction > 0 ? 0 : 1];
      for (const double at : {0.0, 1.0, 0.5}) {
        for (const double off : {-1e-3, -3e-6, -1e-6, -2e-7, 0.0, 2e-7, 1e-6, 3e-6, 1e-3}) {
          const double angle = e.start + at * e.sweep + off;
          const double radius = arc.rx * (0.5 + unit(rng));
          const Vec2 p = e.centre + radius * Vec2(std::cos(angle), std::sin(angle));
          INFO("sweep " << e.sweep << " at " << at << " off " << off);
          CHECK(std::abs(cap.signed_distance(p)) == Approx(brute_distance(cap, p)).margin(1e-12));
        }
      }
    }
  }
}

TEST_CASE("hole: wall, bottom, chamfer and top face distances and normals are exact", "[quick][contact]") {
  const double R = 0.01275, depth = 0.025, c = 0.002;
  const ExtrudedHole hole(Outline::from_section(Section::make(Circle{2 * R})), depth, c, 0.06, 0.05);
  Vec3 n;
  // Bottom, from above, on the axis.
  CHECK(hole.distance({0, 0, -depth + 1e-4}, &n) == Approx(1e-4).margin(kTol));
  CHECK((n - Vec3(0, 0, 1)).norm() < 1e-12);
  // Wall: in the air beside it and in the material behind it; the normal points into the hole.
  CHECK(hole.distance({R - 3e-5, 0, -0.012}, &n) == Approx(3e-5).margin(kTol));
  CHECK((n - Vec3(-1, 0, 0)).norm() < 1e-12);
  CHECK(hole.distance({0, -(R + 2e-5), -0.012}, &n) == Approx(-2e-5).margin(kTol));
  CHECK((n - Vec3(0, 1, 0)).norm() < 1e-12);
  // Chamfer: a point on the 45° face moved along its normal (into the hole and up).
  const double s = c / 2, delta = 4e-5;
  const Vec3 on_face(R + s, 0, -c + s), face_normal = Vec3(-1, 0, 1).normalized();
  CHECK(hole.distance(on_face + delta * face_normal, &n) == Approx(delta).margin(kTol));
  CHECK((n - face_normal).norm() < 1e-12);
  CHECK(hole.distance(on_face - delta * face_normal, &n) == Approx(-delta).margin(kTol));
  // Top face, beyond the chamfer.
  CHECK(hole.distance({R + c + 0.005, 0, 3e-5}, &n) == Approx(3e-5).margin(kTol));
  CHECK((n - Vec3(0, 0, 1)).norm() < 1e-12);
  CHECK(hole.distance({0, R + c + 0.005, -3e-5}, &n) == Approx(-3e-5).margin(kTol));
  // In the bottom's corner the nearer of bottom and wall.
  CHECK(hole.distance({R - 1e-4, 0, -depth + 5e-5}, &n) == Approx(5e-5).margin(kTol));
  // Above the chamfer's top rim, off the bisector: the rim itself is nearest.
  const Vec3 rim(R + c, 0, 0);
  const Vec3 above = rim + Vec3(-1e-4, 0, 2e-4);
  CHECK(hole.distance(above, &n) == Approx((above - rim).norm()).margin(kTol));
  // Inside the material under the top rim: the nearer of the top face and the chamfer.
  CHECK(hole.distance(rim + Vec3(1e-5, 0, -3e-5), &n) == Approx(-std::min(3e-5, 4e-5 / std::sqrt(2.0))).margin(kTol));
}

TEST_CASE("hole: a non-convex L hole is exact in its material, its reflex corner a convex edge", "[quick][contact]") {
  const double mm = 1e-3;
  const ExtrudedHole hole(Outline::polygon({{-10 * mm, -10 * mm}, {10 * mm, -10 * mm}, {10 * mm, 0}, {0, 0},
                                            {0, 10 * mm}, {-10 * mm, 10 * mm}}),
                          0.02, 0.001, 0.05, 0.04);
  Vec3 n;
  // Material in the notch, near the reflex corner at the origin, below the chamfer: the corner line is nearest.
  const Vec3 p(0.3 * mm, 0.4 * mm, -0.01);
  CHECK(hole.distance(p, &n) == Approx(-0.3 * mm).margin(kTol));  // nearer the wall x = 0 (0.3) than y = 0 (0.4)
  CHECK((n - Vec3(-1, 0, 0)).norm() < 1e-12);
  // In the hole facing the corner line.
  CHECK(hole.distance({-0.3 * mm, -0.4 * mm, -0.01}, &n) == Approx(0.5 * mm).margin(kTol));
  // The engine's edge points include the corner line.
  int corner_chains = 0;
  for (const EdgeChain& chain : hole.convex_edges(1e-3, 1e-2)) corner_chains += !chain.closed;
  CHECK(corner_chains == 1);
}

TEST_CASE("peg: side, tip face, chamfer and back face distances, inside and out", "[quick][contact]") {
  const double r = 0.0125, L = 0.08, c = 0.0015;
  const PegDistance peg(Section::make(Circle{2 * r}), L, c);
  Eigen::Vector3d n;
  CHECK(peg.distance({0, 0, 1e-4}, &n) == Approx(1e-4).margin(kTol));  // beyond the tip face
  CHECK((n - Eigen::Vector3d(0, 0, 1)).norm() < 1e-12);
  CHECK(peg.distance({r + 2e-4, 0, -0.04}, &n) == Approx(2e-4).margin(kTol));  // beside the side
  CHECK(peg.distance({0, r - 2e-5, -0.04}, &n) == Approx(-2e-5).margin(kTol));  // just inside it
  CHECK((n - Eigen::Vector3d(0, 1, 0)).norm() < 1e-12);
  CHECK(peg.distance({0, 0, -L - 3e-4}, &n) == Approx(3e-4).margin(kTol));  // behind the back face
  CHECK((n - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);
  const Eigen::Vector3d on_chamfer(r - c / 2, 0, -c / 2), out = Eigen::Vector3d(1, 0, 1).normalized();
  CHECK(peg.distance(on_chamfer - 3e-5 * out, &n) == Approx(-3e-5).margin(kTol));
  CHECK((n - out).norm() < 1e-12);
  // A square peg: its chamfered corner (mitered, as the hull backend builds it).
  const PegDistance square(Section::make(Rectangle{0.04, 0.04}), L, c);
  CHECK(square.distance({0.02 - c - 1e-5, 0.0, -1e-5}, &n) == Approx(-1e-5).margin(kTol));
  CHECK(square.distance({0.02 - c / 2 - 1e-5, 0.02 - c / 2 - 1e-5, -c / 2}, &n) < 0);
}

TEST_CASE("engine: temporal culling gives the same contacts, bit for bit, with fewer distance queries",
          "[quick][contact]") {
  for (const ShapeSpec& spec : {ShapeSpec(Circle{0.025}), ShapeSpec(Polygon{{{0, 0}, {0.030, 0}, {0.015, 0.055}}})}) {
    const Section peg = Section::make(spec);
    const Section hole_section = peg.offset(0.25e-3);
    // As the cell lays it out: P's y is K's -y for a peg tip down, so the outline is mirrored (sim/cell.cc).
    const Vec2 shift = hole_section.centroid_offset() - peg.centroid_offset();
    auto hole = std::make_shared<ExtrudedHole>(
        Outline::from_section(hole_section).mirrored_y(Vec2(shift.x(), -shift.y())), 0.025, 0.002, 0.08, 0.05);
    ContactSettings settings;
    settings.threshold = 0.25e-3 / 4;
    PegHoleContact culled(hole, peg, 0.08, 0.0015, settings);
    settings.temporal_culling = false;
    PegHoleContact fresh(hole, peg, 0.08, 0.0015, settings);
    // The peg tip down (P's z along K's -z), from 3 mm above the opening to the bottom, drifting towards a wall and
    // tilting back and forth, 20 µm a step, with a jump now and then.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-2e-6, 2e-6);
    int queries_culled = 0, queries_fresh = 0, touching = 0;
    for (int step = 0; step < 1600; ++step) {
      double z = 0.003 - 20e-6 * step;
      if (step % 400 == 399) z += 0.002;  // a jump back up
      z = std::max(z, -0.025);
      const double x = std::min(0.4e-3, 1e-6 * step) + jitter(rng), y = 0.1e-3 * std::sin(step * 0.01);
      const double tilt = 2e-3 * std::sin(step * 0.02);
      const Eigen::Isometry3d X_KP = Eigen::Translation3d(x, y, z) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
      ContactSet a, b;
      const int na = culled.collide(X_KP, &a), nb = fresh.collide(X_KP, &b);
      queries_culled += culled.queries();
      queries_fresh += fresh.queries();
      touching += na > 0;
      INFO("step " << step);
      REQUIRE(na == nb);
      REQUIRE(a.manifolds == b.manifolds);
      for (int g = 0; g < a.manifolds; ++g) {
        REQUIRE(a.count[g] == b.count[g]);
        for (int k = 0; k < a.count[g]; ++k) {
          const ContactPoint &p = a.points[g][k], &q = b.points[g][k];
          CHECK(p.id == q.id);
          CHECK(p.distance == q.distance);
          CHECK(p.on_peg_K == q.on_peg_K);
          CHECK(p.on_block_K == q.on_block_K);
          CHECK(p.normal_K == q.normal_K);
        }
      }
    }
    INFO("queries: culled " << queries_culled << ", fresh " << queries_fresh << "; steps touching " << touching);
    CHECK(touching > 400);
    CHECK(queries_culled < queries_fresh);
  }
}

TEST_CASE("engine: the culling's bounds, split into the outline's and the height's, never exceed the distance",
          "[quick][contact]") {
  // Every bound the sweeps may cull by (a point's, 16 points along every chord, a run's) checked against the
  // distance at every step (settings.verify_bounds), over a random walk of the peg: down through the opening
  // towards the bottom, drifting and tilting, yawing, with jumps; convex pegs (chord bounds from the outline's
  // convexity) and a non-convex one (the 1-Lipschitz chord bounds only). Then the same walk with and without the
  // culling: the same contacts bit for bit, fewer queries.
  const std::vector<ShapeSpec> specs = {
      Circle{0.025}, Polygon{{{0, 0}, {0.030, 0}, {0.015, 0.055}}}, Ellipse{0.050, 0.030}, DShape{0.040, 0.050},
      Polygon{{{0, 0}, {0.030, 0}, {0.030, 0.012}, {0.012, 0.012}, {0.012, 0.030}, {0, 0.030}}}};
  for (const ShapeSpec& spec : specs) {
    const Section peg = Section::make(spec);
    const Section hole_section = peg.offset(0.25e-3);
    const Vec2 shift = hole_section.centroid_offset() - peg.centroid_offset();
    auto hole = std::make_shared<ExtrudedHole>(
        Outline::from_section(hole_section).mirrored_y(Vec2(shift.x(), -shift.y())), 0.025, 0.002, 0.08, 0.05);
    ContactSettings settings;
    settings.threshold = 0.25e-3 / 4;
    settings.verify_bounds = true;
    PegHoleContact verified(hole, peg, 0.08, 0.0015, settings);
    settings.verify_bounds = false;
    PegHoleContact culled(hole, peg, 0.08, 0.0015, settings);
    settings.temporal_culling = false;
    PegHoleContact fresh(hole, peg, 0.08, 0.0015, settings);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(-1, 1);
    double x = 0, y = 0, z = 0.003, tilt_x = 0, tilt_y = 0, yaw = 0;
    int touching = 0;
    long queries_culled = 0, queries_fresh = 0;
    for (int step = 0; step < 1200; ++step) {
      z = std::max(-0.0252, z - 25e-6 + 5e-6 * unit(rng));
      if (step % 300 == 299) z += 0.004 * (1 + unit(rng));  // a jump back up
      x = std::clamp(x + 4e-6 * unit(rng), -0.5e-3, 0.5e-3);
      y = std::clamp(y + 4e-6 * unit(rng), -0.5e-3, 0.5e-3);
      tilt_x = std::clamp(tilt_x + 2e-4 * unit(rng), -0.02, 0.02);
      tilt_y = std::clamp(tilt_y + 2e-4 * unit(rng), -0.02, 0.02);
      yaw = std::clamp(yaw + 2e-4 * unit(rng), -0.02, 0.02);
      if (step % 97 == 0) x += 2e-4 * unit(rng);  // a lateral kick
      const Eigen::Isometry3d X_KP = Eigen::Translation3d(x, y, z) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
      ContactSet a, b, c;
      verified.collide(X_KP, &c);
      const int na = culled.collide(X_KP, &a), nb = fresh.collide(X_KP, &b);
      queries_culled += culled.queries();
      queries_fresh += fresh.queries();
      touching += na > 0;
      INFO("step " << step);
      REQUIRE(na == nb);
      REQUIRE(a.manifolds == b.manifolds);
      for (int g = 0; g < a.manifolds; ++g) {
        REQUIRE(a.count[g] == b.count[g]);
        for (int k = 0; k < a.count[g]; ++k) {
          const ContactPoint &p = a.points[g][k], &q = b.points[g][k];
          REQUIRE(p.id == q.id);
          REQUIRE(p.distance == q.distance);
          REQUIRE(p.on_peg_K == q.on_peg_K);
          REQUIRE(p.normal_K == q.normal_K);
        }
      }
    }
    INFO("checks " << verified.bound_checks() << ", touching " << touching << ", queries culled " << queries_culled
                   << ", fresh " << queries_fresh);
    CHECK(verified.bound_checks() > 1000000);
    CHECK(verified.bound_violations() == 0);
    CHECK(touching > 300);
    CHECK(queries_culled < queries_fresh);
  }
}
