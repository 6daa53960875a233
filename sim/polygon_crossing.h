// SPDX-License-Identifier: Apache-2.0
// Where a closed polygon's edges meet themselves: the one test of a simple outline, for Section::make's polygon
// check and the drawing reader's (which names the file and the point). SI units (m).
#pragma once

#include <algorithm>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace armmon::sim {

/// True when the closed segments a-b and c-d share a point within `tolerance` (touching counts: a simple outline
/// may not touch itself).
inline bool segments_meet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                          const Eigen::Vector2d& d, double tolerance) {
  auto cross = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); };
  const Eigen::Vector2d e = b - a, f = d - c;
  const double denominator = cross(e, f);
  auto point_on = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& s0, const Eigen::Vector2d& s1) {
    const Eigen::Vector2d g = s1 - s0;
    const double len2 = g.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - s0).dot(g) / len2, 0.0, 1.0) : 0.0;
    return (p - s0 - t * g).norm() <= tolerance;
  };
  if (point_on(a, c, d) || point_on(b, c, d) || point_on(c, a, b) || point_on(d, a, b)) return true;
  if (denominator == 0) return false;  // parallel and apart
  const double t = cross(c - a, f) / denominator, u = cross(c - a, e) / denominator;
  return t > 0 && t < 1 && u > 0 && u < 1;
}

/// The first pair of edges (i < j; edge i runs from vertex i to vertex i + 1) that are not neighbours and meet
/// within `tolerance`, or none for a simple polygon.
inline std::optional<std::pair<int, int>> first_crossing(const std::vector<Eigen::Vector2d>& v, double tolerance) {
  const int n = static_cast<int>(v.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // neighbours across the closing vertex
      if (segments_meet(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n], tolerance)) return std::make_pair(i, j);
    }
  return std::nullopt;
}

}  // namespace armmon::sim
