// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/bayonet_hole.h"

#include <algorithm>
#include <cmath>

#include "sim/contact/outline.h"

namespace armmon::sim::contact {
namespace {

// m: an edge sample farther than this inside another piece of the void is not on the material's surface.
constexpr double kOnSurface = 1e-9;

struct D2 {
  double d;        // signed, negative inside
  double gx, gy;   // unit gradient
};

// The box [0, length] x [-h, h].
D2 box(double x, double y, double length, double h) {
  const double qx = std::abs(x - 0.5 * length) - 0.5 * length, qy = std::abs(y) - h;
  const double sx = x >= 0.5 * length ? 1 : -1, sy = y >= 0 ? 1 : -1;
  if (qx > 0 && qy > 0) {
    const double d = std::hypot(qx, qy);
    return {d, sx * qx / d, sy * qy / d};
  }
  return qx > qy ? D2{qx, sx, 0} : D2{qy, 0, sy};
}

// The segment from the origin to radius R along (cx, sy) (unit): distance and gradient from (x, y).
D2 ray_segment(double x, double y, double cx, double cy, double R) {
  const double t = std::clamp(x * cx + y * cy, 0.0, R);
  const double dx = x - t * cx, dy = y - t * cy, d = std::hypot(dx, dy);
  if (d < 1e-15) return {0, -cy, cx};
  return {d, dx / d, dy / d};
}

// The circular sector of radius R from angle 0 to A (0 < A < pi), counter-clockwise.
D2 sector(double x, double y, double cA, double sA, double R) {
  const double r = std::hypot(x, y);
  // Within the wedge: on the left of the ray at 0 and on the right of the ray at A.
  const bool in_wedge = y >= 0 && (x * sA - y * cA) >= 0;
  if (in_wedge && r >= R) return {r - R, x / r, y / r};
  if (in_wedge) {
    // Inside: the nearest of the arc and the two bounding rays (their feet lie on the rays, within R).
    D2 best{r - R, r > 1e-15 ? x / r : 1, r > 1e-15 ? y / r : 0};
    const double to0 = y, toA = x * sA - y * cA;
    if (-to0 > best.d) best = {-to0, 0, -1};
    if (-toA > best.d) best = {-toA, -sA, cA};
    return best;
  }
  const D2 a = ray_segment(x, y, 1, 0, R), b = ray_segment(x, y, cA, sA, R);
  return a.d <= b.d ? a : b;
}

// A 2-D piece times the heights [lo, hi] (hi = inf: open upwards): the void's signed distance, exact in and out.
double product(const D2& xy, double z, double lo, double hi, Vec3* g) {
  const double mid = std::isinf(hi) ? 0 : 0.5 * (lo + hi);
  const double dz = std::isinf(hi) ? lo - z : std::abs(z - mid) - 0.5 * (hi - lo);
  const double gz = std::isinf(hi) ? -1 : (z >= mid ? 1 : -1);
  if (xy.d > 0 && dz > 0) {
    const double d = std::hypot(xy.d, dz);
    *g = Vec3(xy.gx * xy.d / d, xy.gy * xy.d / d, gz * dz / d);
    return d;
  }
  if (xy.d > dz) {
    *g = Vec3(xy.gx, xy.gy, 0);
    return xy.d;
  }
  *g = Vec3(0, 0, gz);
  return dz;
}

// Appends the points from a to b (excluding a, including b) at most `spacing` apart.
void line_to(std::vector<Vec3>* chain, const Vec3& b, double spacing) {
  const Vec3 a = chain->back();
  const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
  for (int i = 1; i <= pieces; ++i) chain->push_back(a + (b - a) * i / pieces);
}

}  // namespace

BayonetHole::BayonetHole(double bore_radius, double depth, double chamfer, double block_half_width,
                         double block_height, const BayonetSlots& slots)
    : bore_(Outline::from_section(Section::make(Circle{2 * bore_radius})), depth, chamfer, block_half_width,
            block_height),
      radius_(bore_radius), slots_(slots) {
  const double h = 0.5 * slots.width, A = std::abs(slots.turn);
  if (slots.count < 1) throw ShapeError("bayonet.slots: a bayonet needs at least one slot");
  if (!(slots.width > 0 && h < bore_radius)) throw ShapeError("bayonet.slot_width: must be positive and below the bore's diameter");
  if (!(A > 0 && A <= M_PI / 2)) throw ShapeError("bayonet.turn: must be within (0, 90] degrees either way");
  if (!(slots.outer_radius > bore_radius + chamfer))
    throw ShapeError("bayonet.outer_radius: the slots must reach beyond the chamfer's top outline");
  if (!(std::hypot(slots.outer_radius, h) < block_half_width))
    throw ShapeError("bayonet.outer_radius: the slots leave the block");
  if (!(slots.foot_depth > slots.width + chamfer && slots.foot_depth < depth))
    throw ShapeError("bayonet.foot_depth: the turn must lie below the chamfer and above the bore's bottom");
  if (!(2 * M_PI / slots.count - A - 2 * std::asin(h / bore_radius) > 0))
    throw ShapeError("bayonet.slots: the slots run into each other round the bore");
  for (int k = 0; k < slots.count; ++k) {
    const double a = slots.phase + 2 * M_PI * k / slots.count;
    cos_.push_back(std::cos(a));
    sin_.push_back(std::sin(a));
  }
  turn_cos_ = std::cos(A);
  turn_sin_ = std::sin(A);
}

double BayonetHole::slot_distance(const Vec3& p_K, Vec3* normal_K) const {
  const double h = 0.5 * slots_.width, Ro = slots_.outer_radius, lo = -slots_.foot_depth, hi = lo + slots_.width;
  const double sigma = slots_.turn >= 0 ? 1 : -1;
  double best = -INFINITY;
  for (std::size_t k = 0; k < cos_.size(); ++k) {
    const double c = cos_[k], s = sin_[k];
    // The slot's frame, mirrored so that the turn runs counter-clockwise.
    const double x = c * p_K.x() + s * p_K.y(), y = sigma * (-s * p_K.x() + c * p_K.y());
    // Cheap cull: a sample farther below the floor, or farther out than the slot, than the best so far.
    Vec3 g, g_best = Vec3::Zero();
    double piece = -product(box(x, y, Ro, h), p_K.z(), lo, INFINITY, &g);
    double slot = piece;
    g_best = g;
    piece = -product(sector(x, y, turn_cos_, turn_sin_, Ro), p_K.z(), lo, hi, &g);
    if (piece > slot) slot = piece, g_best = g;
    // The end box, in its own frame (turned by |turn|).
    const double xe = turn_cos_ * x + turn_sin_ * y, ye = -turn_sin_ * x + turn_cos_ * y;
    const D2 e = box(xe, ye, Ro, h);
    piece = -product(D2{e.d, turn_cos_ * e.gx - turn_sin_ * e.gy, turn_sin_ * e.gx + turn_cos_ * e.gy}, p_K.z(), lo,
                     hi, &g);
    if (piece > slot) slot = piece, g_best = g;
    if (slot > best) {
      best = slot;
      if (normal_K) {
        // Out of the material is into the void: minus the void's gradient, back to K.
        const double gx = -g_best.x(), gy = -sigma * g_best.y();
        *normal_K = Vec3(c * gx - s * gy, s * gx + c * gy, -g_best.z());
      }
    }
  }
  return best;
}

double BayonetHole::distance(const Vec3& p_K, Vec3* normal_K) const {
  Vec3 n_slot;
  const double bore = bore_.distance(p_K, normal_K);
  const double slot = slot_distance(p_K, normal_K ? &n_slot : nullptr);
  if (slot > bore) {
    if (normal_K) *normal_K = n_slot;
    return slot;
  }
  return bore;
}

std::vector<EdgeChain> BayonetHole::convex_edges(double spacing, double straight_spacing) const {
  const double h = 0.5 * slots_.width, Ro = slots_.outer_radius, R = radius_, c = bore_.chamfer();
  const double floor = -slots_.foot_depth, ceiling = floor + slots_.width, A = std::abs(slots_.turn);
  const double sigma = slots_.turn >= 0 ? 1 : -1;
  const double wall_x = std::sqrt(R * R - h * h);       // where the entry's sides meet the bore's wall
  const double beta = std::asin(h / R);                  // the same, as an angle about the axis
  std::vector<EdgeChain> candidates;
  for (std::size_t k = 0; k < cos_.size(); ++k) {
    // In the slot's mirrored frame (x along alpha_k, the turn counter-clockwise), then to K.
    std::vector<Vec3> e;
    auto arc = [&](double radius, double z, double from, double to) {
      const int pieces = std::max(1, static_cast<int>(std::ceil(radius * std::abs(to - from) / spacing)));
      for (int i = 0; i <= pieces; ++i) {
        const double t = from + (to - from) * i / pieces;
        e.emplace_back(radius * std::cos(t), radius * std::sin(t), z);
      }
    };
    // The turn's ceiling along the entry's near side (from the sector's outer wall in to the bore), the ceiling's
    // edge on the bore round to the end, down the end's stop, the floor's edge on the bore back to the entry's far
    // side, up that side's edge on the bore wall and its chamfer, out along the top face, across the slot's outer
    // end, in along the near side and down its chamfer and wall to the turn's ceiling.
    e.emplace_back(std::sqrt(Ro * Ro - h * h), h, ceiling);
    line_to(&e, Vec3(wall_x, h, ceiling), straight_spacing);
    e.pop_back();
    arc(R, ceiling, beta, A + beta);
    line_to(&e, Vec3(R * std::cos(A + beta), R * std::sin(A + beta), floor), straight_spacing);
    e.pop_back();
    arc(R, floor, A + beta, -beta);
    line_to(&e, Vec3(wall_x, -h, -c), straight_spacing);
    auto chamfer_side = [&](double y, bool up) {  // the side plane y meets the chamfer's cone r = R + c + z
      const int pieces = std::max(1, static_cast<int>(std::ceil(c * std::sqrt(2.0) / spacing)));
      for (int i = 1; i <= pieces; ++i) {
        const double z = up ? -c + c * i / pieces : -c * i / pieces;
        const double r = R + c + z;
        e.emplace_back(std::sqrt(r * r - h * h), y, z);
      }
    };
    if (c > 0) chamfer_side(-h, true);
    line_to(&e, Vec3(Ro, -h, 0), straight_spacing);
    line_to(&e, Vec3(Ro, h, 0), straight_spacing);
    line_to(&e, Vec3(std::sqrt((R + c) * (R + c) - h * h), h, 0), straight_spacing);
    if (c > 0) chamfer_side(h, false);
    line_to(&e, Vec3(wall_x, h, ceiling), straight_spacing);
    EdgeChain chain;
    for (const Vec3& q : e) {
      const double x = q.x(), y = sigma * q.y();
      chain.points_K.emplace_back(cos_[k] * x - sin_[k] * y, sin_[k] * x + cos_[k] * y, q.z());
    }
    candidates.push_back(std::move(chain));
  }
  // The bore's own rims, and everything above, cut where they run through a slot (or another slot's piece): only
  // points on the material's surface are its edges. A cut ends on the crossing, found by bisection on the chord.
  std::vector<EdgeChain> out;
  auto in_void = [&](const Vec3& p) { return slot_distance(p, nullptr) > kOnSurface; };
  // The bore's rims are circles about the axis: the chord's crossing is carried out to the rim's radius.
  auto crossing = [&](Vec3 inside, Vec3 outside) {  // inside: on the material; outside: in a slot
    const double radius = inside.head<2>().norm();
    for (int i = 0; i < 50; ++i) {
      Vec3 m = 0.5 * (inside + outside);
      m.head<2>() *= radius / m.head<2>().norm();
      (in_void(m) ? outside : inside) = m;
    }
    return inside;
  };
  std::vector<EdgeChain> all = bore_.convex_edges(spacing, straight_spacing);
  for (EdgeChain& chain : candidates) all.push_back(std::move(chain));
  const std::size_t bore_chains = bore_.convex_edges(spacing, straight_spacing).size();
  for (std::size_t ci = 0; ci < all.size(); ++ci) {
    const EdgeChain& chain = all[ci];
    const std::vector<Vec3>& p = chain.points_K;
    const std::size_t n = p.size();
    // A slot's own chain lies on its own boundary: only the bore's rims are cut (with bisection); a slot's chain
    // is checked against the other slots by dropping points.
    std::vector<char> keep(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = ci >= bore_chains ? 1 : !in_void(p[i]);
    if (ci >= bore_chains) {
      out.push_back(chain);
      continue;
    }
    if (std::all_of(keep.begin(), keep.end(), [](char k) { return k != 0; })) {
      out.push_back(chain);
      continue;
    }
    // Start the walk just after a dropped point, so every kept run is whole.
    std::size_t start = 0;
    while (keep[start]) ++start;
    EdgeChain run;
    for (std::size_t step = 1; step <= n; ++step) {
      const std::size_t i = (start + step) % n, before = (start + step + n - 1) % n;
      if (keep[i]) {
        if (run.points_K.empty() && (chain.closed || i > 0)) run.points_K.push_back(crossing(p[i], p[before]));
        run.points_K.push_back(p[i]);
      } else if (!run.points_K.empty()) {
        run.points_K.push_back(crossing(p[before], p[i]));
        out.push_back(std::move(run));
        run = EdgeChain{};
      }
    }
    if (!run.points_K.empty()) out.push_back(std::move(run));
  }
  return out;
}

void BayonetHole::bounds(Vec3* lo_K, Vec3* hi_K) const { bore_.bounds(lo_K, hi_K); }

}  // namespace armmon::sim::contact
