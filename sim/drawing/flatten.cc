// SPDX-License-Identifier: Apache-2.0
#include "sim/drawing/flatten.h"

#include <algorithm>
#include <cmath>

namespace armmon::sim::drawing {
namespace {

constexpr double kPi = 3.14159265358979323846;

int capped(double n) {
  if (!(n >= 1)) return 1;  // also NaN
  return n >= kMaxChordsPerCurve ? kMaxChordsPerCurve : static_cast<int>(n);
}

// Wang's bound on the equal steps of a Bezier of `degree` with largest second difference m.
int bezier_steps(int degree, double m, double tolerance) {
  return capped(std::ceil(std::sqrt(degree * (degree - 1) * m / (8 * tolerance))));
}

}  // namespace

int arc_chords(double radius, double sweep, double tolerance) {
  const double turn = std::abs(sweep);
  if (!(radius > 0) || !(turn > 0)) return 1;
  // Largest angle one chord may span: radius (1 - cos(a / 2)) <= tolerance. Half a turn at most, so a chord never
  // cuts across the circle.
  const double ratio = 1 - tolerance / radius;
  const double most = ratio <= 0 ? kPi : std::min(kPi, 2 * std::acos(ratio));
  return capped(std::ceil(turn / most * (1 - 1e-12)));  // a sweep of exactly k * most takes k chords
}

void flatten_ellipse_arc(const Point& centre, double rx, double ry, double rotation, double start, double sweep,
                         double tolerance, std::vector<Point>* out) {
  const int n = arc_chords(std::max(rx, ry), sweep, tolerance);
  const double c = std::cos(rotation), s = std::sin(rotation);
  for (int k = 1; k < n; ++k) {
    const double t = start + sweep * k / n;
    const double x = rx * std::cos(t), y = ry * std::sin(t);
    out->emplace_back(centre.x() + c * x - s * y, centre.y() + s * x + c * y);
  }
}

void flatten_quadratic(const Point& p0, const Point& p1, const Point& p2, double tolerance, std::vector<Point>* out) {
  const int n = bezier_steps(2, (p0 - 2 * p1 + p2).norm(), tolerance);
  for (int k = 1; k < n; ++k) {
    const double t = static_cast<double>(k) / n, u = 1 - t;
    out->push_back(u * u * p0 + 2 * u * t * p1 + t * t * p2);
  }
}

void flatten_cubic(const Point& p0, const Point& p1, const Point& p2, const Point& p3, double tolerance,
                   std::vector<Point>* out) {
  const double m = std::max((p0 - 2 * p1 + p2).norm(), (p1 - 2 * p2 + p3).norm());
  const int n = bezier_steps(3, m, tolerance);
  for (int k = 1; k < n; ++k) {
    const double t = static_cast<double>(k) / n, u = 1 - t;
    out->push_back(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3);
  }
}

}  // namespace armmon::sim::drawing
