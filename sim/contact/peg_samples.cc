// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/peg_samples.h"

#include <algorithm>
#include <cmath>

#include "sim/contact/outline.h"
#include "sim/contact/peg_pins.h"

namespace armmon::sim::contact {
namespace {

using Vec3 = Eigen::Vector3d;

// The outline of `s` in the frame of `reference` (offsets of one spec move the centroid a little).
std::vector<Vec2> ring(const Section& s, const Section& reference, double spacing, double straight_spacing) {
  std::vector<Vec2> out = Outline::from_section(s).level_points(0, spacing, straight_spacing);
  const Vec2 shift = s.centroid_offset() - reference.centroid_offset();
  for (Vec2& p : out) p += shift;
  return out;
}

// The tip face's rim of a non-convex polygonal peg: its outline eroded by c, as PegDistance's profile makes it (the
// points at depth c): each edge moved in by c, mitered at a convex corner, and round a re-entrant corner an arc of
// radius c about it. In `reference`'s frame (the section's own: polygons are centred).
std::vector<Vec2> eroded_ring(const Section& section, double c, double spacing, double straight_spacing) {
  const std::vector<Vec2> v = section.outline();
  const std::size_t n = v.size();
  auto inward = [&](std::size_t i) {
    const Vec2 e = (v[(i + 1) % n] - v[i]).normalized();
    return Vec2(-e.y(), e.x());
  };
  auto cross = [](const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); };
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t before = (i + n - 1) % n;
    const Vec2 n_in = inward(before), n_out = inward(i);
    Vec2 start;
    if (cross(v[i] - v[before], v[(i + 1) % n] - v[i]) > 0) {
      start = v[i] + c * (n_in + n_out) / (1 + n_in.dot(n_out));  // convex: the two moved lines meet
    } else {
      // Re-entrant: the arc from the previous edge's foot to this one's, about the corner.
      const double a0 = std::atan2(n_in.y(), n_in.x());
      const double turn = std::atan2(cross(n_in, n_out), n_in.dot(n_out));  // negative: clockwise
      const int pieces = std::max(1, static_cast<int>(std::ceil(c * std::abs(turn) / spacing)));
      for (int k = 0; k < pieces; ++k) {
        const double a = a0 + turn * k / pieces;
        out.push_back(v[i] + c * Vec2(std::cos(a), std::sin(a)));
      }
      start = v[i] + c * n_out;
    }
    // Along the moved edge to the next corner's start (its own miter or foot).
    const std::size_t j = (i + 1) % n;
    const Vec2 n_next = inward(j);
    const bool next_convex = cross(v[j] - v[i], v[(j + 1) % n] - v[j]) > 0;
    const Vec2 end = next_convex ? Vec2(v[j] + c * (n_out + n_next) / (1 + n_out.dot(n_next))) : Vec2(v[j] + c * n_out);
    const int pieces = std::max(1, static_cast<int>(std::ceil((end - start).norm() / straight_spacing)));
    for (int k = 0; k < pieces; ++k) out.push_back(start + (end - start) * k / pieces);
  }
  return out;
}

// The peg's body without its pins.
PegSamples sample_body(const Section& section, double length, double tip_chamfer, double spacing,
                       double straight_spacing) {
  PegSamples s;
  s.spacing = spacing;
  s.straight_spacing = straight_spacing;
  const double c = tip_chamfer;
  auto add_ring = [&](const std::vector<Vec2>& r, double z) {
    const int begin = static_cast<int>(s.points_P.size());
    for (const Vec2& p : r) s.points_P.emplace_back(p.x(), p.y(), z);
    s.chains.push_back({begin, static_cast<int>(s.points_P.size()), true});
  };
  auto add_line = [&](const Vec3& a, const Vec3& b) {
    const int begin = static_cast<int>(s.points_P.size());
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / straight_spacing)));
    for (int i = 0; i <= pieces; ++i) s.points_P.push_back(a + (b - a) * i / pieces);
    s.chains.push_back({begin, static_cast<int>(s.points_P.size()), false});
  };
  const std::vector<Vec2> side = ring(section, section, spacing, straight_spacing);
  const std::vector<Corner> corners = section.corners();
  if (!section.convex()) {
    // A non-convex peg: the tip's rim is the erosion (round at a re-entrant corner); only convex corners carry
    // convex vertical and chamfer edges (a re-entrant corner's are concave: the block's own convex edges, its
    // rims, are what meet them, against this peg's exact distance).
    add_ring(c > 0 ? eroded_ring(section, c, spacing, straight_spacing) : side, 0);
    if (c > 0) add_ring(side, -c);
    add_ring(side, -length);
    const std::vector<Vec2> v = section.outline();
    const std::size_t n = v.size();
    for (const Corner& k : corners) {
      if (k.interior_angle >= M_PI) continue;
      const Vec2 p = k.point;
      add_line(Vec3(p.x(), p.y(), -c), Vec3(p.x(), p.y(), -length));
      if (c > 0) {
        const std::size_t i = static_cast<std::size_t>(k.vertex);
        const Vec2 a = (v[i] - v[(i + n - 1) % n]).normalized(), b = (v[(i + 1) % n] - v[i]).normalized();
        const Vec2 n_in(-a.y(), a.x()), n_out(-b.y(), b.x());
        const Vec2 t = p + c * (n_in + n_out) / (1 + n_in.dot(n_out));
        add_line(Vec3(t.x(), t.y(), 0), Vec3(p.x(), p.y(), -c));
      }
    }
    return s;
  }
  const Section tip = c > 0 ? section.offset(-c) : section;
  add_ring(ring(tip, section, spacing, straight_spacing), 0);
  if (c > 0) add_ring(side, -c);
  add_ring(side, -length);
  const std::vector<Corner> tip_corners = tip.corners();
  const Vec2 tip_shift = tip.centroid_offset() - section.centroid_offset();
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const Vec2 v = corners[k].point;
    add_line(Vec3(v.x(), v.y(), -c), Vec3(v.x(), v.y(), -length));
    if (c > 0 && k < tip_corners.size()) {
      const Vec2 t = tip_corners[k].point + tip_shift;
      add_line(Vec3(t.x(), t.y(), 0), Vec3(v.x(), v.y(), -c));
    }
  }
  return s;
}

}  // namespace

PegSamples sample_peg(const Section& section, double length, double tip_chamfer, double spacing,
                      double straight_spacing, const PegPins& pins) {
  PegSamples s = sample_body(section, length, tip_chamfer, spacing, straight_spacing);
  sample_pins(pins, kPinSagitta, &s);
  return s;
}

PegSamples sample_peg(const Section& section, double length, double tip_chamfer, double spacing,
                      double straight_spacing) {
  return sample_body(section, length, tip_chamfer, spacing, straight_spacing);
}

}  // namespace armmon::sim::contact
