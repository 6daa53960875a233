// SPDX-License-Identifier: Apache-2.0
// Non-convex sections (issue #15): the library's L, T, cross, star and U and outlines given as polygons, every
// Section query against closed forms or brute force, and the errors for a crossing outline or a tiny peg.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "daemon/control/shape_syntax.h"
#include "sim/cell.h"
#include "sim/shape.h"
#include "sim/target_point.h"

using armmon::daemon::parse_shape;
using armmon::sim::Polygon;
using armmon::sim::Section;
using armmon::sim::ShapeError;
using Catch::Matchers::Contains;
using Vec2 = Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

Section library(const std::string& name) { return Section::make(parse_shape(name)); }

std::string message_of(const Polygon& p) {
  try {
    (void)Section::make(p);
  } catch (const ShapeError& e) {
    return e.what();
  }
  return "accepted";
}

// Brute force over a fine grid: the area inside, its moments, the deepest point (all by crossing number).
struct Sampled {
  double area = 0, xx = 0, yy = 0, xy = 0, deepest = 0;
};
Sampled sample(const Section& s, int n) {
  const double R = s.circumradius();
  const double h = 2 * R / n;
  Sampled out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec2 p(-R + (i + 0.5) * h, -R + (j + 0.5) * h);
      const double d = s.boundary_distance(p);
      if (d >= 0) continue;
      out.area += h * h;
      out.xx += p.x() * p.x() * h * h;
      out.yy += p.y() * p.y() * h * h;
      out.xy += p.x() * p.y() * h * h;
      out.deepest = std::max(out.deepest, -d);
    }
  return out;
}

}  // namespace

TEST_CASE("non-convex library pegs: L, T, cross, star and U", "[quick][shape]") {
  SECTION("the L: 40 x 40 with arms 16 wide") {
    const Section s = library("l-shape");
    CHECK_FALSE(s.convex());
    // Area 40*16 + 16*24 = 1024 mm^2; centroid at (640*20 + 384*8) / 1024 = 15.5 mm on both axes.
    CHECK(s.area() == Approx(1024e-6).epsilon(1e-12));
    CHECK(s.centroid_offset().x() == Approx(0.0155).epsilon(1e-12));
    CHECK(s.centroid_offset().y() == Approx(0.0155).epsilon(1e-12));
    // Ixx about the centroid: two rectangles by the parallel-axis theorem.
    const double ixx = 40 * std::pow(16.0, 3) / 12 + 640 * std::pow(8 - 15.5, 2) + 16 * std::pow(24.0, 3) / 12 +
                       384 * std::pow(28 - 15.5, 2);
    CHECK(s.area_moments().xx == Approx(ixx * 1e-12).epsilon(1e-10));
    CHECK(s.area_moments().yy == Approx(ixx * 1e-12).epsilon(1e-10));
    // The largest circle touches both outer sides and the re-entrant corner: r = w (2 - sqrt 2), w = 16 mm.
    CHECK(s.inscribed_radius() == Approx(0.016 * (2 - std::sqrt(2.0))).epsilon(1e-9));
    // Farthest from the centroid: the corners at the arms' roots, (40 - 15.5, 0 - 15.5) and its mirror image.
    CHECK(s.circumradius() == Approx(std::hypot(24.5, 15.5) * 1e-3).epsilon(1e-12));
    // Narrowest slot: its hull's, across the diagonal from (0, 0) to the chord (40, 16)-(16, 40).
    CHECK(s.min_width() == Approx(56 / std::sqrt(2.0) * 1e-3).epsilon(1e-12));
    CHECK(s.symmetry_angle() == Approx(2 * kPi));
    // Corners: five of 90 deg, the re-entrant one 270 deg.
    const auto corners = s.corners();
    REQUIRE(corners.size() == 6);
    for (const auto& c : corners) CHECK(c.interior_angle == Approx(c.vertex == 3 ? 1.5 * kPi : kPi / 2));
    // The hull: five of the six vertices; the re-entrant corner (16, 16) is not one.
    CHECK(s.hull_outline().size() == 5);
  }
  SECTION("the cross: fourfold, the largest circle touching the four re-entrant corners") {
    const Section s = library("cross");
    CHECK_FALSE(s.convex());
    CHECK(s.area() == Approx((50 * 16 * 2 - 256) * 1e-6).epsilon(1e-12));
    CHECK(s.centroid_offset().norm() < 1e-15);
    CHECK(s.symmetry_angle() == Approx(kPi / 2));
    CHECK(s.inscribed_radius() == Approx(8 * std::sqrt(2.0) * 1e-3).epsilon(1e-9));
    CHECK(s.min_width() == Approx(33 * std::sqrt(2.0) * 1e-3).epsilon(1e-12));
    int reflex = 0;
    for (const auto& c : s.corners()) reflex += c.interior_angle > kPi;
    CHECK(reflex == 4);
  }
  SECTION("the star: four points, its notches re-entrant") {
    const Section s = library("star");
    CHECK(s.symmetry_angle() == Approx(kPi / 2));
    // The inscribed circle is centred and touches the four notches (11 mm out): the feet of the perpendiculars
    // to the edge lines fall beyond the notches, off the edges.
    CHECK(s.inscribed_radius() == Approx(std::hypot(7.7782, 7.7782) * 1e-3).epsilon(1e-9));
    for (const auto& c : s.corners()) {
      const double point = 2 * std::atan2(7.7782, 28 - 7.7782);
      // Each notch turns back by what the two points beside it turned: the angles sum to (n - 2) pi.
      CHECK(c.interior_angle == Approx(c.vertex % 2 == 0 ? point : 1.5 * kPi - point));
    }
  }
  SECTION("the T and the U: every query against a brute-force grid") {
    for (const char* name : {"t-shape", "u-shape", "l-shape", "star"}) {
      INFO(name);
      const Section s = library(name);
      const Sampled b = sample(s, 1200);
      CHECK(s.area() == Approx(b.area).epsilon(5e-3));
      const auto m = s.area_moments();
      CHECK(m.xx == Approx(b.xx).epsilon(5e-3));
      CHECK(m.yy == Approx(b.yy).epsilon(5e-3));
      CHECK(m.xy == Approx(b.xy).margin(5e-3 * m.xx));
      // The true inscribed radius is at least the deepest grid point's, and within a grid step of it.
      const double step = 2 * s.circumradius() / 1200;
      CHECK(s.inscribed_radius() >= b.deepest - 1e-12);
      CHECK(s.inscribed_radius() <= b.deepest + step);
      // The interior angles of a simple polygon sum to (n - 2) pi.
      double sum = 0;
      for (const auto& c : s.corners()) sum += c.interior_angle;
      CHECK(sum == Approx((s.corners().size() - 2) * kPi));
    }
  }
  SECTION("the U's inscribed circle sits in its base corner, touching the slot's corner") {
    const Section s = library("u-shape");
    // Base 14 thick, arms 14 wide: as the L's corner with w = 14.
    CHECK(s.inscribed_radius() == Approx(0.014 * (2 - std::sqrt(2.0))).epsilon(1e-9));
    // The slot (16 mm wide) is outside: its middle 20 mm up is 8 mm from either wall and 6 mm above the base's top.
    const Vec2 slot = Vec2(0, 0.020) - s.centroid_offset();
    CHECK(s.boundary_distance(slot) == Approx(0.006).epsilon(1e-12));
    CHECK_FALSE(s.contains(slot));
    CHECK(s.contains(Vec2(0.015, 0.030) - s.centroid_offset()));
  }
}

TEST_CASE("non-convex offsets: mitered at every corner, re-entrant ones too", "[quick][shape]") {
  const Section s = library("l-shape");
  const double d = 0.25e-3;
  const Section grown = s.offset(d);
  CHECK_FALSE(grown.convex());
  // Every edge line moves out by d: the mitered L is the L of side 40 + 2d with arms 16 + 2d, its re-entrant corner
  // at (16 + d, 16 + d) of the old frame, so the area grows by the perimeter times d exactly (sharp corners: the
  // outer squares add d^2 each, the re-entrant corner takes one back).
  const double perimeter = 0.16;
  CHECK(grown.area() == Approx(s.area() + perimeter * d + (5 - 1) * d * d).epsilon(1e-12));
  const auto v = grown.outline();
  const Vec2 shift = grown.centroid_offset();
  CHECK((v[3] + shift - Vec2(0.016 + d, 0.016 + d)).norm() < 1e-15);
  CHECK((v[0] + shift - Vec2(-d, -d)).norm() < 1e-15);
  // The re-entrant corner keeps its clearance: from the grown corner to the L's boundary is d.
  CHECK(s.boundary_distance(v[3] + shift - s.centroid_offset()) == Approx(d).epsilon(1e-9));
  // Shrinking (a tip chamfer) and growing back is the identity.
  const Section back = s.offset(-1.5e-3).offset(1.5e-3);
  for (std::size_t i = 0; i < v.size(); ++i)
    CHECK((back.outline()[i] + back.centroid_offset() - s.outline()[i] - s.centroid_offset()).norm() < 1e-15);
  // Shrunk by 1.5 mm, mitered: an L of side 37 with arms 13 wide (not the erosion, whose re-entrant corner is round).
  CHECK(s.offset(-1.5e-3).inscribed_radius() == Approx(0.013 * (2 - std::sqrt(2.0))).epsilon(1e-9));
  // A U grown until its 16 mm slot closes: the slot's floor, between two re-entrant miters, goes first.
  CHECK_THROWS_WITH(library("u-shape").offset(0.0081), Contains("offset: growing by 0.0081 m removes edge 4"));
  CHECK_NOTHROW(library("u-shape").offset(0.0079));
  // A U whose slot narrows to an 8 mm mouth: grown by 4.5 mm its tips cross before any edge goes.
  const Section narrow = Section::make(
      Polygon{{{-0.022, 0}, {0.022, 0}, {0.022, 0.04}, {0.004, 0.04}, {0.008, 0.014}, {-0.008, 0.014}, {-0.004, 0.04},
               {-0.022, 0.04}}});
  CHECK_THROWS_WITH(narrow.offset(0.0045), Contains("cross itself"));
  // Shrunk until an arm goes: an edge goes first.
  CHECK_THROWS_WITH(s.offset(-0.0081), Contains("offset"));
}

TEST_CASE("any simple polygon is a section, a crossing one is one clear line", "[quick][shape]") {
  // A comb: three teeth, ten corners re-entrant or not.
  const Polygon comb{{{0, 0}, {0.05, 0}, {0.05, 0.03}, {0.04, 0.03}, {0.04, 0.01}, {0.03, 0.01}, {0.03, 0.03},
                      {0.02, 0.03}, {0.02, 0.01}, {0.01, 0.01}, {0.01, 0.03}, {0, 0.03}}};
  const Section s = Section::make(comb);
  CHECK_FALSE(s.convex());
  CHECK(s.area() == Approx((50 * 10 + 3 * 10 * 20) * 1e-6).epsilon(1e-12));
  int reflex = 0;
  for (const auto& c : s.corners()) reflex += c.interior_angle > kPi;
  CHECK(reflex == 4);
  CHECK(s.hull_outline().size() == 4);
  CHECK(s.min_width() == Approx(0.03).epsilon(1e-12));
  // The narrowest parts are the teeth (10 mm): the largest circle is in the base under a tooth, by the L rule.
  CHECK(s.inscribed_radius() >= 0.005);

  // A bow tie: edges 0 and 2 cross (edge i runs from vertex i to vertex i + 1).
  CHECK(message_of(Polygon{{{0, 0}, {0.02, 0.02}, {0.02, 0}, {0, 0.02}}}) == "polygon: edges 0 and 2 cross");
  // A pentagram (turns left at every vertex, winds twice): its first crossing pair.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) star.emplace_back(0.01 * std::cos(4 * kPi * k / 5), 0.01 * std::sin(4 * kPi * k / 5));
  CHECK(message_of(Polygon{star}) == "polygon: edges 0 and 2 cross");
  // A hexagon whose last edge, back to the start, cuts through the third: edges 2 and 5 cross, and only they.
  CHECK(message_of(Polygon{{{0, 0}, {0.04, 0}, {0.04, 0.03}, {0.01, 0.03}, {0.02, 0.05}, {0.03, 0.04}}}) ==
        "polygon: edges 2 and 5 cross");
  // Touching counts: a vertex on another edge.
  CHECK_THAT(message_of(Polygon{{{0, 0}, {0.04, 0}, {0.04, 0.04}, {0.02, 0}, {0, 0.04}}}), Contains("cross"));
  // Clockwise, simple: the only complaint is the direction.
  CHECK_THAT(message_of(Polygon{{{0, 0}, {0, 0.04}, {0.016, 0.04}, {0.016, 0.016}, {0.04, 0.016}, {0.04, 0}}}),
             Contains("clockwise"));
}

TEST_CASE("target point of a non-convex section: a hull corner that is a corner of the section", "[quick][target]") {
  using armmon::sim::target_point;
  for (const char* name : {"l-shape", "t-shape", "cross", "star", "u-shape"}) {
    INFO(name);
    const Section s = library(name);
    const auto t = target_point(s);
    CHECK(t.interior_angle < kPi);
    bool on_hull = false;
    for (const Vec2& h : s.hull_outline()) on_hull = on_hull || (h - t.point).norm() < 1e-12;
    CHECK(on_hull);
  }
  // The star leads with a point (42.3 deg), not a notch; the L with a 90 deg hull corner, not the re-entrant one.
  CHECK(target_point(library("star")).interior_angle == Approx(2 * std::atan2(7.7782, 28 - 7.7782)));
  CHECK(target_point(library("l-shape")).vertex != 3);
  // The T's six 90 deg hull corners tie; the stem's feet are farthest from the centroid (which is high, in the bar).
  const auto t = target_point(library("t-shape"));
  CHECK((t.vertex == 0 || t.vertex == 1));
  // The U's corners at its slot's mouth are 90 deg but lie on a hull edge, not at a hull vertex: never chosen.
  const auto u = target_point(library("u-shape"));
  CHECK((u.vertex == 0 || u.vertex == 1 || u.vertex == 2 || u.vertex == 7));
}

TEST_CASE("a section too small for the gripper is one clear line", "[quick][cell]") {
  armmon::sim::CellSettings settings;
  settings.peg_shape = armmon::sim::Rectangle{0.030, 0.008};
  try {
    armmon::sim::Cell cell(settings);
    FAIL("a 8 mm peg was accepted");
  } catch (const std::exception& e) {
    CHECK(std::string(e.what()) == "peg: the section is 8 mm across at its narrowest, too small for the gripper (its "
                                   "jaws close to 10 mm)");
  }
  settings.peg_shape = parse_shape("l-shape");
  try {
    armmon::sim::Cell cell(settings);
    FAIL("a non-convex peg was accepted by the hull backend");
  } catch (const std::exception& e) {
    CHECK_THAT(e.what(), Contains("non-convex peg needs --contact exact"));
  }
}
