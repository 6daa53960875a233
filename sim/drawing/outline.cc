// SPDX-License-Identifier: Apache-2.0
#include "sim/drawing/outline.h"

#include "sim/polygon_crossing.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace armmon::sim::drawing {
namespace {

constexpr double kRelativeTol = 1e-9;  // of the outline's size: equal points, straight-through points

double cross(const Point& a, const Point& b) { return a.x() * b.y() - a.y() * b.x(); }

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string at(const Point& p) { return "(" + num(p.x()) + ", " + num(p.y()) + ") m"; }

// Where segments a-b and c-d meet (they are known to), for the message: an end point of one on the other when
// they overlap, else the crossing.
Point meeting(const Point& a, const Point& b, const Point& c, const Point& d) {
  const Point r = b - a, s = d - c;
  const double den = cross(r, s);
  if (std::abs(den) > 0) return a + r * (cross(c - a, s) / den);
  return c;
}

}  // namespace

sim::Polygon outline_polygon(const Outline& outline, const std::string& where, double tolerance) {
  auto fail = [&where](const std::string& problem) -> void { throw ShapeError(where + ": " + problem); };
  std::vector<Point> v = outline.points;
  if (v.size() < 3) fail("a closed outline needs at least 3 points (got " + std::to_string(v.size()) + ")");
  Point lo = v[0], hi = v[0];
  for (const Point& p : v) {
    if (!p.allFinite()) fail("a point is not finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = (hi - lo).norm();
  if (!(size > 0)) fail("all its points coincide (zero area)");
  // Repeated points, the closing one included.
  std::vector<Point> kept;
  for (const Point& p : v) {
    if (kept.empty() || (p - kept.back()).norm() > kRelativeTol * size) kept.push_back(p);
  }
  while (kept.size() > 1 && (kept.front() - kept.back()).norm() <= kRelativeTol * size) kept.pop_back();
  // Points where the outline goes straight on (a line drawn in pieces, a polyline's repeated direction).
  bool changed = true;
  while (changed && kept.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < kept.size() && kept.size() >= 3; ++i) {
      const Point& prev = kept[(i + kept.size() - 1) % kept.size()];
      const Point& next = kept[(i + 1) % kept.size()];
      const Point chord = next - prev;
      const double off = chord.norm() > 0 ? std::abs(cross(chord, kept[i] - prev)) / chord.norm() : 0;
      if (off <= kRelativeTol * size && (kept[i] - prev).dot(next - kept[i]) >= 0) {
        kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
      }
    }
  }
  const std::size_t n = kept.size();
  if (n < 3) fail("its points lie on one line (zero area)");
  if (n > static_cast<std::size_t>(kMaxPolygonVertices))
    fail("flattened at a chord tolerance of " + num(tolerance) + " m it has " + std::to_string(n) +
         " vertices, more than a section takes (" + std::to_string(kMaxPolygonVertices) +
         "); draw it with fewer or flatter curves, or give a coarser tolerance");
  // Edges that meet anywhere but at the vertex two neighbours share: a self-intersecting outline.
  if (const auto crossing = first_crossing(kept, kRelativeTol * size)) {
    const auto [i, j] = *crossing;
    const Point &a = kept[i], &b = kept[(i + 1) % n], &c = kept[j], &d = kept[(j + 1) % n];
    fail("the outline crosses itself: edges " + std::to_string(i) + " and " + std::to_string(j) + " meet near " +
         at(meeting(a, b, c, d)) + " (a section is one simple outline)");
  }
  double twice_area = 0;
  for (std::size_t i = 0; i < n; ++i) twice_area += cross(kept[i], kept[(i + 1) % n]);
  if (!(std::abs(twice_area) > kRelativeTol * size * size)) fail("it encloses no area");
  if (twice_area < 0) std::reverse(kept.begin(), kept.end());
  return sim::Polygon{kept};
}

}  // namespace armmon::sim::drawing
