// SPDX-License-Identifier: Apache-2.0
// Sections from shape descriptions: properties against closed forms, offsets, and bad input.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "sim/shape.h"

using armmon::sim::Circle;
using armmon::sim::DShape;
using armmon::sim::Ellipse;
using armmon::sim::Polygon;
using armmon::sim::Rectangle;
using armmon::sim::RegularPolygon;
using armmon::sim::Section;
using armmon::sim::ShapeError;
using armmon::sim::ShapeSpec;
using Catch::Matchers::Contains;
using Vec2 = Eigen::Vector2d;

namespace {

constexpr double kPi = 3.14159265358979323846;

Approx near(double value, double epsilon = 1e-12) { return Approx(value).epsilon(epsilon).margin(1e-15); }

// Outward normal and line height of edge i of a counter-clockwise outline.
void edge_line(const std::vector<Vec2>& v, std::size_t i, Vec2* normal, double* height) {
  const Vec2 e = (v[(i + 1) % v.size()] - v[i]).normalized();
  *normal = {e.y(), -e.x()};
  *height = normal->dot(v[i]);
}

// Expects make(spec) to throw a ShapeError whose message contains every fragment.
void expect_rejected(const ShapeSpec& spec, const std::vector<std::string>& fragments) {
  try {
    (void)Section::make(spec);
    FAIL("accepted a bad spec; expected a message with " << fragments.front());
  } catch (const ShapeError& e) {
    INFO(e.what());
    for (const auto& f : fragments) CHECK_THAT(e.what(), Contains(f));
  }
}

}  // namespace

TEST_CASE("circle section matches its formulas", "[quick][shape]") {
  const Section s = Section::make(Circle{0.025});
  CHECK(s.smooth());
  CHECK(s.is_circle());
  CHECK(s.area() == near(kPi * 0.0125 * 0.0125));
  CHECK(s.centroid_offset().norm() == 0);
  CHECK(s.symmetry_angle() == 0);
  CHECK(s.inscribed_radius() == near(0.0125));
  CHECK(s.circumradius() == near(0.0125));
  CHECK(s.min_width() == near(0.025));
  CHECK(s.area_moments().xx == near(kPi * std::pow(0.0125, 4) / 4));
  CHECK(s.boundary_distance({0.02, 0}) == near(0.0075));
  CHECK(s.boundary_distance({0, 0}) == near(-0.0125));
  const auto outline = s.outline(64);
  REQUIRE(outline.size() == 64);
  CHECK(outline[0].x() == near(0.0125));
  for (const Vec2& p : outline) CHECK(p.norm() == near(0.0125));
  // The circumscribed 64-gon is tangent to the circle at its edge midpoints.
  const auto outer = s.circumscribed_outline(64);
  CHECK(outer[0].x() == near(0.0125 / std::cos(kPi / 64)));
  CHECK(((outer[0] + outer[1]) / 2).norm() == near(0.0125));
  // A circle made as an ellipse with equal axes is a circle.
  CHECK(Section::make(Ellipse{0.01, 0.01}).is_circle());
}

TEST_CASE("ellipse section matches its formulas", "[quick][shape]") {
  const double a = 0.015, b = 0.009;  // semi-axes
  const Section s = Section::make(Ellipse{2 * a, 2 * b});
  CHECK(s.smooth());
  CHECK_FALSE(s.is_circle());
  CHECK(s.area() == near(kPi * a * b));
  CHECK(s.symmetry_angle() == near(kPi));
  CHECK(s.inscribed_radius() == near(b));
  CHECK(s.circumradius() == near(a));
  CHECK(s.min_width() == near(2 * b));
  const auto m = s.area_moments();
  CHECK(m.xx == near(kPi * a * a * a * b / 4, 1e-9));
  CHECK(m.yy == near(kPi * a * b * b * b / 4, 1e-9));
  CHECK(std::abs(m.xy) < 1e-18);
  // Points on the outline are on the curve; distances along the axes are exact.
  for (const Vec2& p : s.outline(37)) CHECK(std::abs(s.boundary_distance(p)) < 1e-15);
  CHECK(s.boundary_distance({a + 0.002, 0}) == near(0.002));
  CHECK(s.boundary_distance({0, b + 0.003}) == near(0.003));
  CHECK(s.boundary_distance({0, 0}) == near(-b));
  CHECK(s.contains({a - 1e-6, 0}));
  CHECK_FALSE(s.contains({a + 1e-6, 0}));
  CHECK(s.contains({a + 1e-6, 0}, 2e-6));
}

TEST_CASE("rectangle and square sections match their formulas", "[quick][shape]") {
  const Section r = Section::make(Rectangle{0.03, 0.02});
  CHECK_FALSE(r.smooth());
  CHECK(r.area() == near(6e-4));
  CHECK(r.symmetry_angle() == near(kPi));
  CHECK(r.inscribed_radius() == near(0.01));
  CHECK(r.circumradius() == near(std::hypot(0.015, 0.01)));
  CHECK(r.min_width() == near(0.02));
  CHECK(r.area_moments().xx == near(0.02 * std::pow(0.03, 3) / 12));
  CHECK(r.area_moments().yy == near(0.03 * std::pow(0.02, 3) / 12));
  CHECK(r.outline().size() == 4);
  const Section square = Section::make(Rectangle{0.02, 0.02});
  CHECK(square.symmetry_angle() == near(kPi / 2));
  CHECK(square.boundary_distance({0.0, 0.0}) == near(-0.01));
  CHECK(square.boundary_distance({0.013, 0.0}) == near(0.003));
  CHECK(square.boundary_distance({0.013, 0.014}) == near(5e-3));  // nearest the corner (0.01, 0.01)
}

TEST_CASE("regular polygon sections match their formulas", "[quick][shape]") {
  for (int n : {3, 4, 5, 6, 7, 8, 64}) {
    INFO("sides " << n);
    const double R = 0.012;
    const Section s = Section::make(RegularPolygon{n, 2 * R});
    CHECK(s.area() == near(0.5 * n * R * R * std::sin(2 * kPi / n)));
    CHECK(s.centroid_offset().norm() < 1e-18);
    CHECK(s.symmetry_angle() == near(2 * kPi / n));
    CHECK(s.inscribed_radius() == near(R * std::cos(kPi / n)));
    CHECK(s.circumradius() == near(R));
    CHECK(s.min_width() == near(n % 2 == 0 ? 2 * R * std::cos(kPi / n) : R * (1 + std::cos(kPi / n))));
    CHECK(s.outline()[0].x() == near(R));  // a vertex on +x
    CHECK(std::abs(s.outline()[0].y()) < 1e-18);
  }
}

TEST_CASE("polygon sections are re-centred on their centroid", "[quick][shape]") {
  // A 3-4-5 right triangle (in cm, as metres).
  const Section s = Section::make(Polygon{{{0, 0}, {0.03, 0}, {0, 0.04}}});
  CHECK(s.area() == near(6e-4));
  CHECK(s.centroid_offset().x() == near(0.01));
  CHECK(s.centroid_offset().y() == near(0.04 / 3));
  CHECK(s.symmetry_angle() == near(2 * kPi));
  CHECK(s.inscribed_radius() == near(0.01));  // (a + b - c) / 2
  CHECK(s.min_width() == near(0.024));         // the height over the hypotenuse
  CHECK(s.circumradius() == near(Vec2(-0.01, 0.04 - 0.04 / 3).norm()));
  const auto outline = s.outline();
  REQUIRE(outline.size() == 3);
  CHECK(outline[1].x() == near(0.02));
  CHECK(outline[1].y() == near(-0.04 / 3));
  // A hexagon given as a polygon, and rotated: its symmetry is found.
  std::vector<Vec2> hexagon;
  for (int k = 0; k < 6; ++k) hexagon.emplace_back(0.1 + 0.01 * std::cos(k * kPi / 3 + 0.2), 0.01 * std::sin(k * kPi / 3 + 0.2));
  const Section h = Section::make(Polygon{hexagon});
  CHECK(h.symmetry_angle() == near(kPi / 3));
  CHECK(h.centroid_offset().x() == near(0.1));
  // A kite is symmetric only by reflection, so no rotation maps it onto itself.
  CHECK(Section::make(Polygon{{{0, -0.01}, {0.02, 0}, {0, 0.01}, {-0.005, 0}}}).symmetry_angle() == near(2 * kPi));
}

TEST_CASE("polygon offsets move every edge by exactly the distance", "[quick][shape]") {
  const double d = 2.5e-4;
  for (const ShapeSpec& spec : {ShapeSpec{Rectangle{0.02, 0.02}}, ShapeSpec{Polygon{{{0, 0}, {0.03, 0}, {0.005, 0.02}}}},
                                ShapeSpec{RegularPolygon{3, 0.025}}}) {
    const Section s = Section::make(spec);
    for (double dist : {d, -d, -3e-3}) {
      INFO("offset " << dist);
      const Section o = s.offset(dist);
      CHECK(o.offset_distance() == near(dist));
      // Both outlines in the spec's coordinates, so the edges can be compared.
      auto a = s.outline(), b = o.outline();
      REQUIRE(a.size() == b.size());
      for (auto& p : a) p += s.centroid_offset();
      for (auto& p : b) p += o.centroid_offset();
      for (std::size_t i = 0; i < a.size(); ++i) {
        Vec2 na, nb;
        double ha, hb;
        edge_line(a, i, &na, &ha);
        edge_line(b, i, &nb, &hb);
        CHECK((na - nb).norm() < 1e-12);  // parallel, same side
        CHECK(hb - ha == near(dist, 1e-9));
      }
      CHECK(o.inscribed_radius() == near(s.inscribed_radius() + dist, 1e-9));
      CHECK_FALSE(o.smooth());
    }
  }
  // The square's offset is the square of side s + 2d, its corners kept sharp.
  const Section sq = Section::make(Rectangle{0.02, 0.02}).offset(d);
  CHECK(sq.area() == near(std::pow(0.02 + 2 * d, 2)));
  CHECK(sq.circumradius() == near((0.01 + d) * std::sqrt(2.0)));
  // A circle's diameter grows by 2d.
  CHECK(Section::make(Circle{0.025}).offset(d).min_width() == near(0.025 + 2 * d));
  CHECK(Section::make(Circle{0.025}).offset(d).is_circle());
}

TEST_CASE("shrinking past the inscribed radius throws", "[quick][shape]") {
  CHECK_THROWS_AS(Section::make(Rectangle{0.02, 0.01}).offset(-0.005), ShapeError);
  CHECK_THROWS_AS(Section::make(RegularPolygon{6, 0.02}).offset(-0.009), ShapeError);
  CHECK_THROWS_AS(Section::make(Circle{0.02}).offset(-0.01), ShapeError);
  CHECK_THROWS_WITH(Section::make(Rectangle{0.02, 0.01}).offset(-0.006), Contains("offset"));
  CHECK_NOTHROW(Section::make(Rectangle{0.02, 0.01}).offset(-0.0049));
  // An ellipse 30 x 10 mm has its smallest radius of curvature, 5^2/15 mm, at the ends of the major axis.
  CHECK_NOTHROW(Section::make(Ellipse{0.03, 0.01}).offset(-0.0016));
  CHECK_THROWS_WITH(Section::make(Ellipse{0.03, 0.01}).offset(-0.0017), Contains("curvature"));
}

TEST_CASE("ellipse offsets are the true parallel curve", "[quick][shape]") {
  const Section base = Section::make(Ellipse{0.03, 0.016});
  for (double d : {2.5e-4, 3e-3, -1.5e-3}) {
    INFO("offset " << d);
    const Section o = base.offset(d);
    CHECK(o.smooth());
    CHECK(o.offset_distance() == near(d));
    // Every outline point lies at distance d from the base ellipse, and the base at -d from the offset.
    double worst = 0;
    for (const Vec2& p : o.outline(200)) worst = std::max(worst, std::abs(base.boundary_distance(p) - d));
    for (const Vec2& p : base.outline(200)) worst = std::max(worst, std::abs(o.boundary_distance(p) + d));
    CHECK(worst < 1e-12);
    // The circumscribed outline's edges touch the curve from outside.
    const auto outer = o.circumscribed_outline(64);
    for (std::size_t k = 0; k < outer.size(); ++k) {
      CHECK(o.boundary_distance(outer[k]) >= -1e-13);
    }
    CHECK(o.inscribed_radius() == near(0.008 + d));
    CHECK(o.circumradius() == near(0.015 + d));
    CHECK(o.min_width() == near(0.016 + 2 * d));
    // Steiner's area against the areas of inscribed polygons, Richardson-extrapolated (error ~1/N^4).
    const double coarse = Section::make(Polygon{o.outline(256)}).area();
    const double fine = Section::make(Polygon{o.outline(512)}).area();
    CHECK(o.area() == Approx((4 * fine - coarse) / 3).epsilon(1e-8));
  }
  // Offsets compose.
  CHECK(base.offset(1e-3).offset(-1e-3).boundary_distance({0.015, 0}) == near(0.0, 1e-12));
}

namespace {

// A D as a fine polygon through its outline (in the D's frame), and the Richardson-extrapolated value of a
// property of it: chords of m and 2m per half circle err by c / m^2 + O(1 / m^4).
double extrapolated(const Section& d, double (*property)(const Section&)) {
  const double coarse = property(Section::make(Polygon{d.outline(250)}));
  const double fine = property(Section::make(Polygon{d.outline(500)}));
  return (4 * fine - coarse) / 3;
}

}  // namespace

TEST_CASE("D sections match their formulas", "[quick][shape]") {
  // A half disc of diameter 40 mm on a 40 x 30 mm rectangle: arc radius r = 20 mm, straight sides h = 30 mm.
  const double W = 0.04, H = 0.05, r = 0.02, h = 0.03;
  const Section s = Section::make(DShape{W, H});
  CHECK_FALSE(s.smooth());
  CHECK_FALSE(s.is_circle());
  CHECK(s.is_d());
  const double area = 2 * r * h + kPi * r * r / 2;
  CHECK(s.area() == near(area));
  // The centroid, above the arc's centre by (2 r^3 / 3 - r h^2) / area; the arc's centre is at H/2 - r.
  CHECK(s.centroid_offset().x() == 0);
  CHECK(s.centroid_offset().y() == near(H / 2 - r + (2 * r * r * r / 3 - r * h * h) / area));
  CHECK(s.symmetry_angle() == near(2 * kPi));  // a mirror symmetry is not a rotation
  CHECK(s.inscribed_radius() == near(r));      // h >= r: the arc's whole circle fits
  CHECK(s.min_width() == near(W));
  CHECK(s.min_curvature_radius() == near(r));
  // Against fine polygons through the outline (Richardson-extrapolated).
  CHECK(s.area() == near(extrapolated(s, [](const Section& p) { return p.area(); }), 1e-9));
  CHECK(s.area_moments().xx == near(extrapolated(s, [](const Section& p) { return p.area_moments().xx; }), 1e-8));
  CHECK(s.area_moments().yy == near(extrapolated(s, [](const Section& p) { return p.area_moments().yy; }), 1e-8));
  CHECK(std::abs(s.area_moments().xy) < 1e-20);
  const Section fine = Section::make(Polygon{s.outline(500)});
  CHECK(fine.centroid_offset().norm() < 1e-6);  // the polygon's centroid is the D's (to its chord error)
  CHECK(s.circumradius() == near(fine.circumradius(), 1e-5));
  CHECK(s.min_width() == near(fine.min_width(), 1e-6));
  // The outline: the flat side's ends first, then the arc; every point on the boundary, counter-clockwise.
  const auto outline = s.outline(64);
  REQUIRE(outline.size() == 2 + 33);
  CHECK(outline[0].x() == near(-r));
  CHECK(outline[1].x() == near(r));
  CHECK(outline[0].y() == near(-H / 2 - s.centroid_offset().y()));
  for (const Vec2& p : outline) CHECK(std::abs(s.boundary_distance(p)) < 1e-15);
  CHECK_NOTHROW(Section::make(Polygon{outline}));
  CHECK(Section::make(Polygon{s.outline(3)}).outline().size() == 5);  // two chords on the arc
  // The corners: the flat side's ends, 90 degrees each.
  const auto corners = s.corners();
  REQUIRE(corners.size() == 2);
  for (int i = 0; i < 2; ++i) {
    CHECK(corners[i].vertex == i);
    CHECK(corners[i].interior_angle == near(kPi / 2));
    CHECK((corners[i].point - outline[i]).norm() == 0);
  }
  // The circumscribed outline holds the D and every edge touches it.
  const auto outer = s.circumscribed_outline(64);
  REQUIRE(outer.size() == 2 + 32);
  for (std::size_t i = 0; i < outer.size(); ++i) {
    CHECK(s.boundary_distance(outer[i]) >= -1e-15);
    double nearest = INFINITY;
    for (int k = 0; k <= 100; ++k)
      nearest = std::min(nearest, std::abs(s.boundary_distance(outer[i] + (outer[(i + 1) % outer.size()] - outer[i]) * (k / 100.0))));
    CHECK(nearest < 1e-15);
  }
  // Distances: exact along the axes and against the fine polygon elsewhere.
  const Vec2 c = s.outline()[1] + Vec2(-r, h);  // the arc's centre, in the section's frame
  CHECK(s.boundary_distance(c + Vec2(0, r + 0.003)) == near(0.003));
  CHECK(s.boundary_distance(c + Vec2(0, r - 0.004)) == near(-0.004));
  CHECK(s.boundary_distance(c + Vec2(r + 0.002, -0.01)) == near(0.002));
  CHECK(s.boundary_distance(c + Vec2(0, -h - 0.001)) == near(0.001));
  CHECK(s.boundary_distance(c + Vec2(r + 0.003, -h - 0.004)) == near(0.005));  // nearest the corner
  CHECK(s.boundary_distance(c + Vec2(r + 0.003, 0.004)) == near(std::hypot(r + 0.003, 0.004) - r));  // the arc
  CHECK(s.boundary_distance(c) == near(-r));
  for (int k = 0; k < 200; ++k) {
    const Vec2 p(0.05 * std::cos(0.7 * k) * (k % 7) / 6, 0.05 * std::sin(1.3 * k) * (k % 5) / 4);
    INFO("point " << p.transpose());
    CHECK(s.boundary_distance(p) == Approx(fine.boundary_distance(p)).margin(1e-6));
    CHECK(s.contains(p) == (s.boundary_distance(p) <= 0));
  }
  CHECK(s.contains(c + Vec2(0, r - 1e-6)));
  CHECK_FALSE(s.contains(c + Vec2(0, r + 1e-6)));
  CHECK(s.contains(c + Vec2(0, r + 1e-6), 2e-6));
}

TEST_CASE("short Ds and half discs: the inscribed circle and the width change over", "[quick][shape]") {
  // h < r: the largest circle touches the flat side and the arc, half the height across.
  const Section low = Section::make(DShape{0.04, 0.025});  // r = 20, h = 5 mm
  CHECK(low.inscribed_radius() == near(0.0125));
  CHECK(low.min_width() == near(0.025));
  CHECK(low.inscribed_radius() == near(Section::make(Polygon{low.outline(500)}).inscribed_radius(), 1e-4));
  CHECK(low.circumradius() == near(Section::make(Polygon{low.outline(500)}).circumradius(), 1e-5));
  // A short D's centroid is above its arc's centre.
  CHECK(low.centroid_offset().y() > 0.025 / 2 - 0.02);
  // A half disc: the arc ends on the corners, which are not repeated.
  const Section half = Section::make(DShape{0.04, 0.02});
  const auto outline = half.outline(64);
  CHECK(outline.size() == 2 + 31);
  CHECK_NOTHROW(Section::make(Polygon{outline}));
  CHECK_NOTHROW(Section::make(Polygon{half.circumscribed_outline(64)}));
  CHECK(half.area() == near(kPi * 0.0004 / 2));
  CHECK(half.centroid_offset().y() == near(-0.01 + 4 * 0.02 / (3 * kPi)));
  CHECK(half.corners().size() == 2);
  CHECK(half.corners()[1].interior_angle == near(kPi / 2));
  // Growing a half disc gives it straight sides; it cannot shrink (its straight sides are gone already).
  CHECK(half.offset(1e-3).outline(64).size() == 2 + 33);
  CHECK_THROWS_WITH(half.offset(-1e-4), Contains("straight sides"));
}

TEST_CASE("D offsets: the arc grows about its centre, the corners stay mitered", "[quick][shape]") {
  const double W = 0.04, H = 0.05;
  const Section s = Section::make(DShape{W, H});
  for (double d : {2.5e-4, 2e-3, -1.5e-3, -0.015}) {
    INFO("offset " << d);
    const Section o = s.offset(d);
    CHECK(o.is_d());
    CHECK(o.offset_distance() == near(d));
    // The offset is the D of width W + 2d and height H + 2d, in the spec's coordinates.
    const Section same = Section::make(DShape{W + 2 * d, H + 2 * d});
    CHECK((o.centroid_offset() - same.centroid_offset()).norm() < 1e-15);
    const auto a = o.outline(64), b = same.outline(64);
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) CHECK((a[i] - b[i]).norm() < 1e-15);
    // Every point of the smaller one's boundary is |d| inside the larger (the arcs are concentric, the
    // corners mitered, so the larger holds the smaller grown by a disc of radius |d|).
    const Section& inner = d > 0 ? s : o;
    const Section& outer = d > 0 ? o : s;
    double worst = 0;
    for (const Vec2& p : inner.outline(200)) {
      const Vec2 q = p + inner.centroid_offset() - outer.centroid_offset();
      worst = std::max(worst, std::abs(outer.boundary_distance(q) + std::abs(d)));
    }
    CHECK(worst < 1e-15);
    CHECK(o.area() == near(same.area()));
    CHECK(o.min_width() == near(W + 2 * d));
  }
  CHECK(s.offset(1e-3).offset(-1e-3).area() == near(s.area()));
  CHECK(s.offset(-0.01).offset(0.01).outline().size() == s.outline().size());
  // Shrinking a short D (straight sides 5 mm) past its straight sides would leave no D: it throws, as a
  // polygon losing an edge; shrinking a tall one by its arc's radius leaves nothing.
  const Section low = Section::make(DShape{0.04, 0.025});
  CHECK_NOTHROW(low.offset(-0.0049));
  CHECK_THROWS_WITH(low.offset(-0.0051), Contains("straight sides"));
  CHECK_NOTHROW(s.offset(-0.0199));
  CHECK_THROWS_WITH(s.offset(-0.02), Contains("leaves nothing"));
}

TEST_CASE("bad shape specs throw ShapeError naming the parameter", "[quick][shape]") {
  expect_rejected(DShape{0.04, 0.019}, {"d.height", "at least d.width/2"});
  expect_rejected(DShape{-0.04, 0.05}, {"d.width", "positive"});
  expect_rejected(DShape{0.04, NAN}, {"d.height"});
  expect_rejected(Circle{-0.01}, {"circle.diameter", "positive"});
  expect_rejected(Circle{0}, {"circle.diameter"});
  expect_rejected(Circle{NAN}, {"circle.diameter"});
  expect_rejected(Ellipse{0.02, -0.01}, {"ellipse.minor"});
  expect_rejected(Ellipse{-0.02, 0.01}, {"ellipse.major"});
  expect_rejected(Ellipse{0.01, 0.02}, {"ellipse.minor", "major"});
  expect_rejected(Rectangle{0.01, -1}, {"rectangle.height"});
  expect_rejected(Rectangle{0, 1}, {"rectangle.width"});
  expect_rejected(RegularPolygon{2, 0.02}, {"regular_polygon.sides", "at least 3"});
  expect_rejected(RegularPolygon{6, -0.02}, {"regular_polygon.circumscribed_diameter"});
  expect_rejected(Polygon{{{0, 0}, {0.01, 0}}}, {"polygon", "at least 3"});
  expect_rejected(Polygon{{{0, 0}, {0, 0.01}, {0.01, 0.01}, {0.01, 0}}}, {"polygon", "clockwise"});
  expect_rejected(Polygon{{{0, 0}, {0.005, 0}, {0.01, 0}, {0, 0.01}}}, {"polygon", "vertex 1", "collinear"});
  expect_rejected(Polygon{{{0, 0}, {0.01, 0}, {0.01, 0}, {0, 0.01}}}, {"polygon", "vertex 2", "repeats"});
  expect_rejected(Polygon{{{0, 0}, {0.01, 0}, {0.02, 0}}}, {"polygon", "collinear"});  // zero area
  expect_rejected(Polygon{{{0, 0}, {0, 0}, {0, 0}}}, {"polygon", "zero area"});
  expect_rejected(Polygon{{{0, 0}, {NAN, 0}, {0, 0.01}}}, {"polygon", "vertex 1", "finite"});
  // A pentagram turns left at every vertex but winds twice: its edges cross.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) star.emplace_back(0.01 * std::cos(4 * kPi * k / 5), 0.01 * std::sin(4 * kPi * k / 5));
  expect_rejected(Polygon{star}, {"polygon", "edges 0 and 2 cross"});
  CHECK_THROWS_AS(Section::make(Circle{0.01}).outline(2), ShapeError);
}
