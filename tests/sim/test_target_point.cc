// SPDX-License-Identifier: Apache-2.0
// Target points (paper, section V) for the peg library and for shapes made here, against brute force and
// closed forms; the library's sizes; shapes with no usable target point.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "daemon/control/shape_syntax.h"
#include "sim/target_point.h"

using namespace armmon::sim;  // NOLINT: test file
using armmon::daemon::describe_shape;
using armmon::daemon::parse_shape;
using armmon::daemon::peg_library_names;
using Catch::Matchers::Contains;
using Vec2 = Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180; }

// Interior angle at b of the corner a-b-c, by the law of cosines' dot product: nothing shared with the code.
double corner_angle(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = (a - b).normalized(), v = (c - b).normalized();
  return std::acos(std::clamp(u.dot(v), -1.0, 1.0));
}

// The area centroid of a polygon by a triangle fan from its first vertex.
Vec2 fan_centroid(const std::vector<Vec2>& v) {
  Vec2 sum = Vec2::Zero();
  double area = 0;
  for (std::size_t i = 1; i + 1 < v.size(); ++i) {
    const Vec2 e1 = v[i] - v[0], e2 = v[i + 1] - v[0];
    const double a = (e1.x() * e2.y() - e1.y() * e2.x()) / 2;
    sum += a * (v[0] + v[i] + v[i + 1]) / 3;
    area += a;
  }
  return sum / area;
}

// The rule, by brute force over the polygon's own vertices (given in any frame): the index of the target
// vertex. Smallest angle (ties within 1e-6 rad), then farthest from the centroid (ties within 1e-9 of the
// largest distance), then the smallest counter-clockwise angle from +x about the centroid.
int brute_force_vertex(const std::vector<Vec2>& v, int* tied) {
  const int n = static_cast<int>(v.size());
  std::vector<double> angle(n);
  for (int i = 0; i < n; ++i) angle[i] = corner_angle(v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
  const double smallest = *std::min_element(angle.begin(), angle.end());
  const Vec2 c = fan_centroid(v);
  double reach = 0, far = 0;
  for (const Vec2& p : v) reach = std::max(reach, (p - c).norm());
  std::vector<int> candidates;
  for (int i = 0; i < n; ++i)
    if (angle[i] <= smallest + 1e-6) candidates.push_back(i), far = std::max(far, (v[i] - c).norm());
  *tied = static_cast<int>(candidates.size());
  int best = -1;
  double best_polar = INFINITY;
  for (int i : candidates) {
    if ((v[i] - c).norm() < far - 1e-9 * reach) continue;
    double polar = std::atan2(v[i].y() - c.y(), v[i].x() - c.x());
    if (polar < 0) polar += 2 * kPi;
    if (polar >= 2 * kPi - 1e-9) polar = 0;
    if (polar < best_polar) best_polar = polar, best = i;
  }
  return best;
}

// The largest distance between two points of the section (its largest caliper width), from a fine outline.
double across(const Section& s) {
  if (s.is_circle()) return s.min_width();
  const auto points = s.outline(720);
  double d = 0;
  for (const Vec2& p : points)
    for (const Vec2& q : points) d = std::max(d, (p - q).norm());
  return d;
}

// The radius of the circle through three points.
double circle_radius(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - a;
  const double twice_area = std::abs(u.x() * v.y() - u.y() * v.x());
  return (b - a).norm() * (c - b).norm() * (c - a).norm() / (2 * twice_area);
}

// Checks what every target point must satisfy.
void check_consistent(const Section& s, const TargetPoint& t) {
  CHECK(std::abs(s.boundary_distance(t.point)) < 1e-12);
  CHECK(t.direction.norm() == Approx(1).epsilon(1e-14));
  CHECK((t.direction - t.point.normalized()).norm() < 1e-14);
  CHECK_FALSE(t.reason.empty());
  if (t.vertex >= 0) {
    CHECK((s.outline()[t.vertex] - t.point).norm() == 0);
    CHECK(t.radius_of_curvature == 0);
    CHECK(t.interior_angle < kPi);
  } else {
    CHECK(t.interior_angle == kPi);
    CHECK(t.radius_of_curvature > 0);
  }
}

Section library(const std::string& name) { return Section::make(parse_shape(name)); }

}  // namespace

TEST_CASE("target points of the peg library", "[quick][target]") {
  SECTION("round: no preferred point, no orientation needed") {
    const Section s = library("round");
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK_FALSE(t.needs_orientation);
    CHECK(t.reason == "round: any point; no orientation needed");
    CHECK((t.point - Vec2(0.0125, 0)).norm() < 1e-15);
    CHECK(t.radius_of_curvature == Approx(0.0125));
    CHECK(t.candidates == 0);
    CHECK(t.symmetric_tie);
  }
  SECTION("square and rectangle: four 90 deg corners tie; the first counter-clockwise from +x") {
    for (const char* name : {"square", "rectangle"}) {
      INFO(name);
      const Section s = library(name);
      const TargetPoint t = target_point(s);
      check_consistent(s, t);
      CHECK(t.needs_orientation);
      CHECK(t.interior_angle == Approx(kPi / 2));
      CHECK(t.candidates == 4);
      CHECK(t.symmetric_tie);
      CHECK(t.vertex == 2);  // (+w/2, +h/2)
      CHECK(t.point.x() > 0);
      CHECK(t.point.y() > 0);
      CHECK_THAT(t.reason, Contains("vertex 2 has the smallest interior angle (90 deg)") &&
                               Contains("4 corners that tie lie at the same distance") && Contains("counter-clockwise"));
    }
  }
  SECTION("triangle: the sharp apex of the paper's figure 2") {
    const Section s = library("triangle");
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.vertex == 2);
    CHECK(t.interior_angle == Approx(2 * std::atan(15.0 / 55)));
    CHECK(t.candidates == 1);
    CHECK_FALSE(t.symmetric_tie);
    CHECK(t.reason == "vertex 2 has the smallest interior angle (30.5 deg)");
    // The apex, (15, 55) mm, from the centroid (15, 55/3) mm: straight up.
    CHECK(t.point.x() == Approx(0).margin(1e-15));
    CHECK(t.point.y() == Approx(0.055 * 2 / 3));
    CHECK(t.direction.y() == Approx(1));
  }
  SECTION("regular polygons: vertex 0, on +x") {
    for (const auto& [name, sides] : std::map<std::string, int>{{"equilateral", 3}, {"pentagon", 5}, {"hexagon", 6}}) {
      INFO(name);
      const Section s = library(name);
      const TargetPoint t = target_point(s);
      check_consistent(s, t);
      CHECK(t.vertex == 0);
      CHECK(t.interior_angle == Approx(kPi * (sides - 2) / sides));
      CHECK(t.candidates == sides);
      CHECK(t.symmetric_tie);
      CHECK((t.point - Vec2(0.025, 0)).norm() < 1e-15);
    }
  }
  SECTION("ellipse: the +x end of the major axis, radius of curvature b^2/a") {
    const Section s = library("ellipse");
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.needs_orientation);
    CHECK((t.point - Vec2(0.025, 0)).norm() < 1e-15);
    CHECK(t.radius_of_curvature == Approx(0.015 * 0.015 / 0.025));
    CHECK(t.candidates == 2);
    CHECK(t.symmetric_tie);
    CHECK_THAT(t.reason, Contains("smallest radius of curvature (9 mm)"));
  }
  SECTION("d: a 90 deg corner of its flat side, not a point of its arc") {
    const Section s = library("d");
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.interior_angle == Approx(kPi / 2));
    CHECK(t.radius_of_curvature == 0);
    CHECK(t.candidates == 2);
    CHECK(t.symmetric_tie);
    // The rule: both corners are as far from the centroid; the first counter-clockwise from +x is the left one
    // (about 229 deg; the right one is at about 311 deg).
    CHECK(t.vertex == 0);
    CHECK(t.point.x() == Approx(-0.02));
    CHECK(t.point.y() == Approx(-0.025 - s.centroid_offset().y()));
    CHECK_THAT(t.reason, Contains("d: vertex 0, a corner of the flat side") && Contains("a corner beats the arc") &&
                             Contains("radius of curvature 20 mm"));
  }
}

TEST_CASE("every library peg is about 40 to 60 mm across and no narrower than 25 mm", "[quick][target]") {
  const std::vector<std::string> names = peg_library_names();
  const std::vector<std::string> expected = {"round", "square", "rectangle", "triangle", "equilateral",
                                             "pentagon", "hexagon", "ellipse", "d", "l-shape",
                                             "t-shape", "cross", "star", "u-shape"};
  CHECK(names == expected);
  for (const std::string& name : names) {
    const Section s = library(name);
    const double wide = across(s), narrow = s.min_width();
    INFO(name << ": " << wide * 1e3 << " mm across, " << narrow * 1e3 << " mm at the narrowest");
    CHECK(narrow >= 0.025 - 1e-12);
    // The round peg stays the paper's 25 mm (its demonstration, the cell's default); it needs no target point.
    if (name == "round") {
      CHECK(wide == Approx(0.025));
    } else {
      CHECK(wide >= 0.040);
      CHECK(wide <= 0.060);
    }
    CHECK_NOTHROW(target_point(s));
  }
  // The D in the syntax: (d W H), printed back.
  CHECK(describe_shape(parse_shape("(d 40 50)")) == "(d 40 50)");
  const auto d = std::get<DShape>(parse_shape("d"));
  CHECK(d.width == Approx(0.04));
  CHECK(d.height == Approx(0.05));
  CHECK_THROWS_WITH(parse_shape("(d 40)"), Contains("d: height: expected a number"));
  CHECK_THROWS_WITH(Section::make(parse_shape("(d 40 10)")), Contains("d.height"));
}

TEST_CASE("a kite and right triangles", "[quick][target]") {
  SECTION("kite: the sharp nose, 2 atan(1/2)") {
    const Section s = Section::make(Polygon{{{0, -0.01}, {0.02, 0}, {0, 0.01}, {-0.005, 0}}});
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.vertex == 1);
    CHECK(t.interior_angle == Approx(2 * std::atan(0.5)));
    CHECK(t.candidates == 1);
    CHECK(t.reason == "vertex 1 has the smallest interior angle (53.1 deg)");
  }
  SECTION("isosceles right triangle: a 45 deg corner, not the 90 deg one") {
    const Section s = Section::make(Polygon{{{0, 0}, {0.04, 0}, {0, 0.04}}});
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.interior_angle == Approx(kPi / 4));
    CHECK(t.candidates == 2);
    // Both 45 deg corners are 29.8 mm from the centroid (a mirror pair); polar angles 333 deg (vertex 1) and
    // 117 deg (vertex 2): vertex 2.
    CHECK(t.symmetric_tie);
    CHECK(t.vertex == 2);
    CHECK_THAT(t.reason, Contains("first counter-clockwise from +x is taken (at 116.6 deg)"));
  }
  SECTION("3-4-5 right triangle: the 36.9 deg corner") {
    const Section s = Section::make(Polygon{{{0, 0}, {0.03, 0}, {0, 0.04}}});
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.vertex == 2);
    CHECK(t.interior_angle == Approx(std::atan(0.75)));
    CHECK(t.candidates == 1);
  }
  SECTION("two equal sharpest corners at different distances: the farther one") {
    // A quadrilateral with 60 deg at A and at C (and 110, 130 deg between), built along its edge directions.
    auto dir = [](double degrees) { return Vec2(std::cos(deg(degrees)), std::sin(deg(degrees))); };
    const double ab = 0.04, bc = 0.03;
    // Closing 40 (0 deg) + 30 (70 deg) + q (190 deg) + t (240 deg) = 0 for q and t.
    Eigen::Matrix2d m;
    m << dir(190).x(), dir(240).x(), dir(190).y(), dir(240).y();
    const Vec2 qt = m.inverse() * (-(ab * dir(0) + bc * dir(70)));
    const Vec2 A(0, 0), B = A + ab * dir(0), C = B + bc * dir(70), D = C + qt.x() * dir(190);
    const Section s = Section::make(Polygon{{A, B, C, D}});
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.interior_angle == Approx(kPi / 3));
    CHECK(t.candidates == 2);
    CHECK_FALSE(t.symmetric_tie);
    const Vec2 c = s.centroid_offset();
    const int farther = (A - c).norm() > (C - c).norm() ? 0 : 2;
    CHECK(t.vertex == farther);
    CHECK_THAT(t.reason, Contains("of the 2 corners that tie it is the farthest from the centroid"));
    int tied = 0;
    CHECK(brute_force_vertex({A, B, C, D}, &tied) == farther);
  }
}

TEST_CASE("random convex polygons against a brute-force angle check", "[quick][target]") {
  std::mt19937_64 rng(20240607);
  std::uniform_real_distribution<double> unit(0, 1);
  int with_ties = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::vector<Vec2> v;
    const double size = 0.01 + 0.05 * unit(rng);
    const Vec2 shift(0.1 * (unit(rng) - 0.5), 0.1 * (unit(rng) - 0.5));
    const double turn = 2 * kPi * unit(rng);
    if (trial % 3 == 2) {
      // Ties on purpose: regular polygons (all corners tie) and rectangles, turned and moved.
      const int n = 3 + static_cast<int>(unit(rng) * 9);
      const double aspect = trial % 2 ? 1.0 : 0.3 + unit(rng);
      if (n == 4 && aspect != 1.0) {
        for (const Vec2& p : {Vec2(-1, -aspect), Vec2(1, -aspect), Vec2(1, aspect), Vec2(-1, aspect)})
          v.push_back(p * size);
      } else {
        for (int k = 0; k < n; ++k) v.push_back(size * Vec2(std::cos(2 * kPi * k / n), std::sin(2 * kPi * k / n)));
      }
    } else {
      // Points at sorted random parameters on a random ellipse: always strictly convex.
      const int n = 3 + static_cast<int>(unit(rng) * 14);
      std::vector<double> t(n);
      for (double& x : t) x = 2 * kPi * unit(rng);
      std::sort(t.begin(), t.end());
      const double b = size * (0.2 + 0.8 * unit(rng));
      for (double x : t) v.emplace_back(size * std::cos(x), b * std::sin(x));
    }
    const Eigen::Rotation2Dd rotation(turn);
    for (Vec2& p : v) p = rotation * p + shift;
    Section s = Section::make(Polygon{{{0, 0}, {1, 0}, {0, 1}}});
    try {
      s = Section::make(Polygon{v});
    } catch (const ShapeError&) {
      continue;  // a random draw with two points too close: not this test's business
    }
    INFO("trial " << trial << ": " << describe_shape(s.spec()));
    int tied = 0;
    const int expected = brute_force_vertex(v, &tied);
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.vertex == expected);
    CHECK(t.candidates == tied);
    const int n = static_cast<int>(v.size());
    double smallest = INFINITY;
    for (int i = 0; i < n; ++i) smallest = std::min(smallest, corner_angle(v[(i + n - 1) % n], v[i], v[(i + 1) % n]));
    CHECK(t.interior_angle == Approx(smallest).epsilon(1e-12));
    if (tied > 1) ++with_ties;
  }
  CHECK(with_ties > 100);
}

TEST_CASE("an ellipse's radius of curvature against the formula", "[quick][target]") {
  for (const auto& [major, minor] : std::vector<std::pair<double, double>>{{0.05, 0.03}, {0.03, 0.01}, {0.04, 0.039}}) {
    const double a = major / 2, b = minor / 2;
    INFO("ellipse " << major << " x " << minor);
    const Section s = Section::make(Ellipse{major, minor});
    const TargetPoint t = target_point(s);
    check_consistent(s, t);
    CHECK(t.radius_of_curvature == Approx(b * b / a).epsilon(1e-14));
    CHECK((t.point - Vec2(a, 0)).norm() < 1e-16);  // the +x end of the major axis
    CHECK((t.direction - Vec2(1, 0)).norm() < 1e-16);
    // Independently: circles through three nearby points of the curve. At the major axis's end the radius
    // tends to b^2/a (error O(h^2)); everywhere else it is larger.
    auto on = [&](double u) { return Vec2(a * std::cos(u), b * std::sin(u)); };
    const double h = 1e-4;
    CHECK(circle_radius(on(-h), on(0), on(h)) == Approx(b * b / a).epsilon(1e-6));
    for (int k = 1; k < 100; ++k) {
      const double u = kPi * k / 100;
      CHECK(circle_radius(on(u - h), on(u), on(u + h)) > t.radius_of_curvature);
    }
    // The parallel curve (a hole's section) keeps the point; its radius grows by the offset.
    const Section o = s.offset(2.5e-4);
    const TargetPoint to = target_point(o);
    check_consistent(o, to);
    CHECK(to.radius_of_curvature == Approx(b * b / a + 2.5e-4).epsilon(1e-14));
    CHECK((to.point - Vec2(a + 2.5e-4, 0)).norm() < 1e-16);
    const auto fine = o.outline(20000);
    CHECK(circle_radius(fine.back(), fine[0], fine[1]) == Approx(to.radius_of_curvature).epsilon(1e-5));
  }
}

TEST_CASE("the D's target point is one of its two 90 deg corners", "[quick][target]") {
  for (const DShape& d : {DShape{0.04, 0.05}, DShape{0.03, 0.06}, DShape{0.04, 0.025}, DShape{0.04, 0.02}}) {
    INFO("d " << d.width << " x " << d.height);
    const Section s = Section::make(d);
    for (double offset : {0.0, 2.5e-4, -1e-3}) {
      if (offset < 0 && d.height <= d.width / 2 - offset) continue;  // a half disc cannot shrink
      INFO("offset " << offset);
      const Section o = s.offset(offset);
      const TargetPoint t = target_point(o);
      check_consistent(o, t);
      CHECK(t.interior_angle == Approx(kPi / 2));
      CHECK(t.candidates == 2);
      CHECK(t.symmetric_tie);
      CHECK(t.vertex == 0);  // the left end of the flat side: at the smaller polar angle of the mirror pair
      const auto corners = o.corners();
      REQUIRE(corners.size() == 2);
      CHECK((t.point - corners[0].point).norm() == 0);
      CHECK(corners[0].point.norm() == Approx(corners[1].point.norm()).epsilon(1e-14));
      CHECK(t.point.x() < 0);
      CHECK(t.point.y() < 0);
    }
  }
}

TEST_CASE("errors: non-convex, degenerate, no usable target point", "[quick][target]") {
  auto message = [](auto make) -> std::string {
    try {
      (void)target_point(make());
    } catch (const ShapeError& e) {
      return e.what();
    }
    return "no error";
  };
  // Never a Section, so never a target point: Section::make says what is wrong.
  CHECK_THAT(message([] { return Section::make(parse_shape("(polygon (0 0) (40 0) (0 40) (40 40))")); }),
             Contains("polygon: edges 1 and 3 cross"));
  CHECK_THAT(message([] { return Section::make(Polygon{{{0, 0}, {0.01, 0}, {0.02, 0}}}); }), Contains("collinear"));
  CHECK_THAT(message([] { return Section::make(Polygon{{{0, 0}, {0, 0}, {0, 0}}}); }), Contains("zero area"));
  CHECK_THAT(message([] { return Section::make(Polygon{{{0, 0}, {0.01, 0}}}); }), Contains("at least 3 vertices"));
  CHECK_THAT(message([] { return Section::make(Polygon{{{0, 0}, {0, 0.01}, {0.01, 0}}}); }), Contains("clockwise"));
  CHECK_THAT(message([] { return Section::make(Circle{0}); }), Contains("circle.diameter must be positive"));
  // A polygon so nearly round that no corner turns by 1 degree: no usable target point.
  const std::string round = message([] { return Section::make(RegularPolygon{400, 0.05}); });
  CHECK_THAT(round, Contains("no usable target point") && Contains("turns by only 0.9 deg") && Contains("circle"));
  CHECK_THROWS_AS(target_point(Section::make(RegularPolygon{400, 0.05})), TargetPointError);
  CHECK_NOTHROW(target_point(Section::make(RegularPolygon{300, 0.05})));  // 1.2 deg: still a corner
}
