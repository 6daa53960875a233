// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/extruded_hole.h"

#include <cmath>
#include <string>

#include "sim/contact/profile.h"

namespace armmon::sim::contact {

ExtrudedHole::ExtrudedHole(Outline outline_K, double depth, double chamfer, double block_half_width,
                           double block_height)
    : outline_(std::move(outline_K)), depth_(depth), chamfer_(chamfer), half_width_(block_half_width),
      height_(block_height) {
  if (!(depth > 0 && depth < block_height)) throw ShapeError("hole.depth must be positive and below the block's height");
  if (!(chamfer >= 0 && chamfer < depth)) throw ShapeError("hole.chamfer must be in [0, depth)");
  if (!(outline_.bounding_radius() + chamfer < block_half_width))
    throw ShapeError("hole.block_half_width: the chamfer's top outline leaves the block");
}

double ExtrudedHole::distance(const Vec3& p_K, Vec3* normal_K) const { return distance(p_K, normal_K, nullptr); }

double ExtrudedHole::distance(const Vec3& p_K, Vec3* normal_K, OutlineDistance* outline_K) const {
  const OutlineDistance d2 = outline_.distance(p_K.head<2>());
  if (outline_K) *outline_K = d2;
  const ProfileDistance d = hole_profile(d2.distance, p_K.z(), depth_, chamfer_);
  if (normal_K) {
    normal_K->x() = d.gradient.x() * d2.normal.x();
    normal_K->y() = d.gradient.x() * d2.normal.y();
    normal_K->z() = d.gradient.y();
  }
  return d.distance;
}

std::vector<EdgeChain> ExtrudedHole::convex_edges(double spacing, double straight_spacing) const {
  std::vector<EdgeChain> out;
  // The chamfer's two rims (one rim when there is no chamfer): the profile's two convex corners, swept round.
  auto rim = [&](double level, double z) {
    EdgeChain chain;
    chain.closed = true;
    for (const Vec2& p : outline_.level_points(level, spacing, straight_spacing)) chain.points_K.emplace_back(p.x(), p.y(), z);
    out.push_back(std::move(chain));
  };
  rim(0, -chamfer_);
  if (chamfer_ > 0) rim(chamfer_, 0);
  // A reflex corner of the outline is a convex vertical edge of the material, continued up the chamfer along the
  // grown corners' miter line. (Convex corners of the hole and the bottom's edge are re-entrant for the material:
  // only the peg's own corners and edges can touch there, and those are sampled on the peg.)
  for (const Outline::Corner& c : outline_.corners()) {
    if (c.interior_angle <= M_PI) continue;
    EdgeChain chain;
    const double wall = depth_ - chamfer_;
    const int pieces = std::max(1, static_cast<int>(std::ceil(wall / straight_spacing)));
    for (int k = 0; k <= pieces; ++k) chain.points_K.emplace_back(c.point.x(), c.point.y(), -depth_ + wall * k / pieces);
    if (chamfer_ > 0) {
      const Vec2 miter = (c.normal_in + c.normal_out) / (1 + c.normal_in.dot(c.normal_out));
      const int up =
          std::max(1, static_cast<int>(std::ceil(chamfer_ * std::sqrt(1 + miter.squaredNorm()) / straight_spacing)));
      for (int k = 1; k <= up; ++k) {
        const double s = chamfer_ * k / up;
        const Vec2 q = c.point + s * miter;
        chain.points_K.emplace_back(q.x(), q.y(), -chamfer_ + s);
      }
    }
    out.push_back(std::move(chain));
  }
  return out;
}

void ExtrudedHole::bounds(Vec3* lo_K, Vec3* hi_K) const {
  *lo_K = Vec3(-half_width_, -half_width_, -height_);
  *hi_K = Vec3(half_width_, half_width_, 0);
}

}  // namespace armmon::sim::contact
