// SPDX-License-Identifier: Apache-2.0
// Curves to chords within a stated tolerance (sim/drawing/flatten.h): the chord counts, and the distance of every
// point of the true curve from the polyline, measured densely.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>

#include "sim/drawing/flatten.h"

using namespace armmon::sim::drawing;

namespace {

constexpr double kPi = 3.14159265358979323846;

double segment_distance(const Point& p, const Point& a, const Point& b) {
  const Point e = b - a;
  const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (a + t * e - p).norm();
}

// The largest distance from the curve (sampled at 20000 points) to the polyline start, interior..., end.
double deviation(const std::function<Point(double)>& curve, std::vector<Point> interior) {
  std::vector<Point> poly{curve(0)};
  poly.insert(poly.end(), interior.begin(), interior.end());
  poly.push_back(curve(1));
  double worst = 0;
  for (int k = 0; k <= 20000; ++k) {
    const Point p = curve(k / 20000.0);
    double best = INFINITY;
    for (std::size_t i = 0; i + 1 < poly.size(); ++i) best = std::min(best, segment_distance(p, poly[i], poly[i + 1]));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

TEST_CASE("an arc's chords: the fewest whose sagitta is within the tolerance", "[quick][drawing]") {
  // r (1 - cos(a / 2)) <= t: for r = 20, t = 0.01 one chord spans at most 2 acos(0.9995) = 0.0632 rad.
  const double most = 2 * std::acos(1 - 0.01 / 20);
  CHECK(arc_chords(20, 2 * kPi, 0.01) == static_cast<int>(std::ceil(2 * kPi / most)));
  CHECK(arc_chords(20, -kPi / 2, 0.01) == static_cast<int>(std::ceil(kPi / 2 / most)));
  CHECK(arc_chords(20, 3 * most, 0.01) == 3);  // an exact multiple takes no extra chord
  CHECK(arc_chords(1, kPi, 5) == 1);           // a tolerance beyond the radius: half a turn per chord
  CHECK(arc_chords(1, 2 * kPi, 5) == 2);
  CHECK(arc_chords(1, 2 * kPi, 1e-30) == kMaxChordsPerCurve);  // capped, for the outline to report
}

TEST_CASE("arcs, ellipses and Beziers flatten within the tolerance and not much finer", "[quick][drawing]") {
  for (const double t : {0.1, 0.01, 0.001}) {
    INFO("tolerance " << t);
    std::vector<Point> arc;
    flatten_ellipse_arc({1, 2}, 20, 20, 0, 0.3, 2.0, t, &arc);
    const double d_arc = deviation([](double s) { return Point(1 + 20 * std::cos(0.3 + 2 * s), 2 + 20 * std::sin(0.3 + 2 * s)); }, arc);
    CHECK(d_arc <= t);
    CHECK(d_arc > t / 4);  // the count is the fewest: each chord's sagitta is near the bound

    std::vector<Point> ellipse;  // a rotated ellipse, clockwise
    flatten_ellipse_arc({0, 0}, 25, 15, 0.5, 0, -2 * kPi, t, &ellipse);
    const double c = std::cos(0.5), s = std::sin(0.5);
    CHECK(deviation([&](double u) {
            const double x = 25 * std::cos(-2 * kPi * u), y = 15 * std::sin(-2 * kPi * u);
            return Point(c * x - s * y, s * x + c * y);
          }, ellipse) <= t);

    const Point q0{0, 0}, q1{20, 30}, q2{40, 0};
    std::vector<Point> quad;
    flatten_quadratic(q0, q1, q2, t, &quad);
    CHECK(deviation([&](double u) { return Point((1 - u) * (1 - u) * q0 + 2 * u * (1 - u) * q1 + u * u * q2); }, quad) <= t);

    const Point b0{0, 0}, b1{0, 15}, b2{25, 30}, b3{40, -5};
    std::vector<Point> cubic;
    flatten_cubic(b0, b1, b2, b3, t, &cubic);
    const double d_cubic = deviation([&](double u) {
      const double v = 1 - u;
      return Point(v * v * v * b0 + 3 * v * v * u * b1 + 3 * v * u * u * b2 + u * u * u * b3);
    }, cubic);
    CHECK(d_cubic <= t);
    CHECK(d_cubic > t / 20);  // Wang's bound is conservative, not wasteful
  }
  std::vector<Point> straight;  // a Bezier whose control points are on its chord, evenly: one chord
  flatten_cubic({0, 0}, {1, 0}, {2, 0}, {3, 0}, 0.01, &straight);
  CHECK(straight.empty());
}
