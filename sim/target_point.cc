// SPDX-License-Identifier: Apache-2.0
#include "sim/target_point.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <variant>
#include <vector>

#include "sim/geometry_support.h"

namespace armmon::sim {
namespace {

// Distances from the centroid tie within this fraction of the circumradius; polar angles this close
// below 2 pi count as 0 (a vertex on +x a rounding error below the axis).
constexpr double kDistanceTieTol = kRoundingTol;
constexpr double kPolarWrapTol = kRoundingTol;

// v with `decimals` decimals, trailing zeros (and a bare point) dropped: 30.5, 90, 12.25.
std::string fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  std::string s(text);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}
std::string deg(double rad) { return fixed(rad * 180 / kPi, 1) + " deg"; }
std::string mm(double m) { return fixed(m * 1e3, 2) + " mm"; }

// Counter-clockwise from +x, in [0, 2 pi).
double polar_angle(const Vec2& p) {
  double a = std::atan2(p.y(), p.x());
  if (a < 0) a += 2 * kPi;
  if (a >= 2 * kPi - kPolarWrapTol) a = 0;
  return a;
}

struct Candidate {
  Vec2 point;
  double interior_angle;
  int vertex;
};

// The tie rule (target_point.h, rule 4) over points tied on the primary rule. Returns the chosen one's
// index; *left is how many survived the distance rule, *clause says how the choice was made ("" for one).
std::size_t break_tie(const std::vector<Candidate>& tied, double circumradius, const char* noun, int* left,
                      std::string* clause) {
  double farthest = 0;
  for (const Candidate& c : tied) farthest = std::max(farthest, c.point.norm());
  std::vector<std::size_t> far;
  for (std::size_t i = 0; i < tied.size(); ++i)
    if (tied[i].point.norm() >= farthest - kDistanceTieTol * circumradius) far.push_back(i);
  std::size_t best = far.front();
  for (std::size_t i : far)
    if (polar_angle(tied[i].point) < polar_angle(tied[best].point)) best = i;
  *left = static_cast<int>(far.size());
  const std::string n = std::to_string(tied.size());
  if (tied.size() == 1) {
    clause->clear();
  } else if (far.size() == 1) {
    *clause = "; of the " + n + " " + noun + " that tie it is the farthest from the centroid (" + mm(farthest) + ")";
  } else {
    *clause = "; " + (far.size() == tied.size() ? n : std::to_string(far.size()) + " of the " + n) + " " + noun +
              " that tie lie at the same distance from the centroid (" + mm(farthest) +
              "), so the first counter-clockwise from +x is taken (at " + deg(polar_angle(tied[best].point)) + ")";
  }
  return best;
}

TargetPoint finish(TargetPoint t) {
  t.direction = t.point.normalized();
  return t;
}

TargetPoint round_point(const Section& s) {
  TargetPoint t;
  t.point = {s.circumradius(), 0};
  t.interior_angle = kPi;
  t.radius_of_curvature = s.min_curvature_radius();
  t.reason = "round: any point; no orientation needed";
  t.symmetric_tie = true;
  t.candidates = 0;
  t.needs_orientation = false;
  return finish(t);
}

// A smooth section that is not a circle: an ellipse or its parallel curve. Its radius of curvature,
// (a^2 sin^2 t + b^2 cos^2 t)^(3/2) / (a b) plus the offset, is least at t = 0 and pi: the two ends of the
// major axis, at +-circumradius on x (the parallel curve shares the ellipse's normals, so the same points).
TargetPoint smooth_point(const Section& s) {
  const double a = s.circumradius();
  const std::vector<Candidate> tied = {{Vec2(a, 0), kPi, -1}, {Vec2(-a, 0), kPi, -1}};
  int left = 0;
  std::string clause;
  const std::size_t best = break_tie(tied, a, "points", &left, &clause);
  TargetPoint t;
  t.point = tied[best].point;
  t.interior_angle = kPi;
  t.radius_of_curvature = s.min_curvature_radius();
  t.candidates = static_cast<int>(tied.size());
  t.symmetric_tie = left > 1;
  t.reason = "smooth: the ends of the major axis have the smallest radius of curvature (" + mm(t.radius_of_curvature) +
             ")" + clause;
  return finish(t);
}

TargetPoint corner_point(const Section& s, const std::vector<Corner>& corners) {
  double smallest = INFINITY;
  for (const Corner& c : corners) smallest = std::min(smallest, c.interior_angle);
  const auto sharpest = std::find_if(corners.begin(), corners.end(), [&](const Corner& c) { return c.interior_angle == smallest; });
  if (kPi - smallest < kMinCornerTurn)
    throw TargetPointError("target point: no usable target point: the sharpest corner (vertex " +
                           std::to_string(sharpest->vertex) + ", " + deg(smallest) + ") turns by only " +
                           deg(kPi - smallest) + ", less than " + deg(kMinCornerTurn) +
                           ", so the polygon is round for every practical purpose; describe it as a circle, which "
                           "needs no orientation");
  std::vector<Candidate> tied;
  for (const Corner& c : corners)
    if (c.interior_angle <= smallest + kAngleTieTolerance) tied.push_back({c.point, c.interior_angle, c.vertex});
  int left = 0;
  std::string clause;
  const std::size_t best = break_tie(tied, s.circumradius(), "corners", &left, &clause);
  TargetPoint t;
  t.point = tied[best].point;
  t.interior_angle = tied[best].interior_angle;
  t.radius_of_curvature = 0;
  t.candidates = static_cast<int>(tied.size());
  t.symmetric_tie = left > 1;
  t.vertex = tied[best].vertex;
  const std::string which = "vertex " + std::to_string(t.vertex);
  if (s.is_d()) {
    // Rule 2: a corner (radius 0) beats the arc; the straight sides meet the arc tangentially (no corner).
    t.reason = "d: " + which + ", a corner of the flat side, has the smallest interior angle (" + deg(t.interior_angle) +
               "); a corner beats the arc (radius of curvature " + mm(s.min_curvature_radius()) + ")" + clause;
  } else {
    t.reason = which + " has the smallest interior angle (" + deg(t.interior_angle) + ")" + clause;
  }
  return finish(t);
}

}  // namespace

TargetPoint target_point(const Section& section) {
  if (section.is_circle()) return round_point(section);
  std::vector<Corner> corners = section.corners();
  if (!section.convex()) {
    // Rule 6: only a corner of the convex hull can lead: it is the part of the tip that reaches past every other
    // over the hole's matching corner. A re-entrant corner (interior angle above pi) never is one; a convex corner
    // on a hull edge (a U's at the mouth of its slot) cannot lead either.
    const std::vector<Eigen::Vector2d> hull = section.hull_outline();
    const double tolerance = 1e-9 * section.circumradius();
    std::vector<Corner> on_hull;
    for (const Corner& c : corners)
      for (const Eigen::Vector2d& h : hull)
        if (c.interior_angle < kPi && (c.point - h).norm() <= tolerance) {
          on_hull.push_back(c);
          break;
        }
    corners = std::move(on_hull);
  }
  if (!corners.empty()) return corner_point(section, corners);
  if (!std::holds_alternative<Ellipse>(section.spec()))
    throw TargetPointError("target point: no rule for this smooth section (only circles and ellipses are smooth)");
  return smooth_point(section);
}

}  // namespace armmon::sim
