// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/outline.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <variant>

namespace armmon::sim::contact {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Where on an edge its nearest point lies: the edge's junctions need the pseudo-normal for the sign.
enum class Foot { kInterior, kStart, kEnd };

struct EdgeFoot {
  double distance;
  Vec2 closest;
  Vec2 normal;  // outward unit normal of the edge at `closest` (interior feet only)
  Foot where;
};

Vec2 tangent(const Edge& e, double t) {
  if (e.kind == Edge::Kind::kSegment) return (e.b - e.a).normalized();
  const Vec2 d(-e.rx * std::sin(t), e.ry * std::cos(t));
  return (e.sweep > 0 ? 1.0 : -1.0) * d.normalized();
}
Vec2 outward(const Vec2& t) { return {t.y(), -t.x()}; }

// Parameter offset of angle t from the arc's start along its sweep's direction, in [0, 2 pi).
double along(const Edge& e, double t) {
  double s = (e.sweep > 0 ? t - e.start : e.start - t);
  s = std::fmod(s, kTwoPi);
  if (s < 0) s += kTwoPi;
  return s;
}
bool on_arc(const Edge& e, double t) { return std::abs(e.sweep) >= kTwoPi || along(e, t) <= std::abs(e.sweep); }

EdgeFoot nearer_end(const EdgeEnds& e, const Vec2& p) {
  const Vec2 s = e.start, f = e.end;
  const double ds = (p - s).norm(), df = (p - f).norm();
  return ds <= df ? EdgeFoot{ds, s, Vec2::Zero(), Foot::kStart} : EdgeFoot{df, f, Vec2::Zero(), Foot::kEnd};
}

EdgeFoot segment_foot(const Edge& e, const Vec2& p) {
  const Vec2 d = e.b - e.a;
  const double t = (p - e.a).dot(d) / d.squaredNorm();
  if (t <= 0) return {(p - e.a).norm(), e.a, Vec2::Zero(), Foot::kStart};
  if (t >= 1) return {(p - e.b).norm(), e.b, Vec2::Zero(), Foot::kEnd};
  const Vec2 c = e.a + t * d;
  return {(p - c).norm(), c, outward(d.normalized()), Foot::kInterior};
}

EdgeFoot circle_foot(const Edge& e, const EdgeEnds& ends, const Vec2& p) {
  // No trigonometry: the foot is along the radius through p; the arc's range is checked only for a partial arc,
  // and by its angle only near the arc's ends (well inside or well outside, the radius's angle from the arc's
  // middle tells).
  const Vec2 q = p - e.centre;
  const double len = q.norm();
  if (!(len > 0)) return nearer_end(ends, p);
  const Vec2 radial = q / len;
  if (std::abs(e.sweep) < kTwoPi && !(q.dot(ends.middle) > len * ends.cos_inside)) {
    if (q.dot(ends.middle) < len * ends.cos_outside || !on_arc(e, std::atan2(q.y(), q.x()))) return nearer_end(ends, p);
  }
  return {std::abs(len - e.rx), e.centre + e.rx * radial, e.sweep > 0 ? radial : Vec2(-radial), Foot::kInterior};
}

// f'(t)/2 for f(t) = |E(t) - p|^2: (E(t) - p) . E'(t).
double ellipse_slope(const Edge& e, const Vec2& q, double t) {
  const double c = std::cos(t), s = std::sin(t);
  return (e.rx * c - q.x()) * (-e.rx * s) + (e.ry * s - q.y()) * (e.ry * c);
}

EdgeFoot ellipse_arc_foot(const Edge& e, const EdgeEnds& ends, const Vec2& p) {
  const Vec2 q = p - e.centre;
  Vec2 foot;
  const double d = ellipse_foot(e.rx, e.ry, q, &foot);
  if (std::abs(e.sweep) >= kTwoPi) {
    // The whole ellipse: the normal is the implicit function's gradient at the foot (no trigonometry).
    const Vec2 g(foot.x() / (e.rx * e.rx), foot.y() / (e.ry * e.ry));
    return {d, foot + e.centre, (e.sweep > 0 ? 1.0 : -1.0) * g.normalized(), Foot::kInterior};
  }
  const double t_global = std::atan2(foot.y() / e.ry, foot.x() / e.rx);
  if (on_arc(e, t_global)) return {d, foot + e.centre, outward(tangent(e, t_global)), Foot::kInterior};
  // The global foot is off the arc: the nearest point is an end or another local minimum of |E(t) - p| on it
  // (at most four critical points on an ellipse). Bracket the slope's sign changes on 32 pieces, then bisect.
  EdgeFoot best = nearer_end(ends, p);
  constexpr int kPieces = 32;
  const double step = e.sweep / kPieces;
  double t0 = e.start, g0 = (e.sweep > 0 ? 1 : -1) * ellipse_slope(e, q, t0);
  for (int k = 1; k <= kPieces; ++k) {
    const double t1 = e.start + k * step;
    const double g1 = (e.sweep > 0 ? 1 : -1) * ellipse_slope(e, q, t1);
    if (g0 < 0 && g1 > 0) {  // a minimum along the direction of travel
      double lo = t0, hi = t1;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((e.sweep > 0 ? 1 : -1) * ellipse_slope(e, q, mid) < 0 ? lo : hi) = mid;
      }
      const double t = 0.5 * (lo + hi);
      const Vec2 c = e.point(t);
      const double dc = (p - c).norm();
      if (dc < best.distance) best = {dc, c, outward(tangent(e, t)), Foot::kInterior};
    }
    t0 = t1;
    g0 = g1;
  }
  return best;
}

EdgeFoot edge_foot(const Edge& e, const EdgeEnds& ends, const Vec2& p) {
  switch (e.kind) {
    case Edge::Kind::kSegment:
      return segment_foot(e, p);
    case Edge::Kind::kCircularArc:
      return circle_foot(e, ends, p);
    case Edge::Kind::kEllipticalArc:
      break;
  }
  return ellipse_arc_foot(e, ends, p);
}

// The largest value of the Lagrange parameter's root bracket: Eberly, "Distance from a point to an ellipse".
double robust_length(double v0, double v1) { return std::sqrt(v0 * v0 + v1 * v1); }  // no overflow at metre scale

}  // namespace

Vec2 Edge::point(double t) const {
  if (kind == Kind::kSegment) return a + t * (b - a);
  return centre + Vec2(rx * std::cos(t), ry * std::sin(t));
}
Vec2 Edge::start_point() const { return kind == Kind::kSegment ? a : point(start); }
Vec2 Edge::end_point() const { return kind == Kind::kSegment ? b : point(start + sweep); }

double ellipse_foot(double a, double b, const Vec2& p, Vec2* foot) {
  // Work in the first quadrant with e0 >= e1; map back by signs and a swap.
  const bool swap = a < b;
  const double e0 = swap ? b : a, e1 = swap ? a : b;
  const double y0 = std::abs(swap ? p.y() : p.x()), y1 = std::abs(swap ? p.x() : p.y());
  double x0 = 0, x1 = 0;
  if (y1 > 0) {
    if (y0 > 0) {
      const double z0 = y0 / e0, z1 = y1 / e1, g = z0 * z0 + z1 * z1 - 1;
      if (g != 0) {
        // g(s) = (r0 z0 / (s + r0))^2 + (z1 / (s + 1))^2 - 1 is convex and decreasing on [s_lo, s_hi], where its
        // root is. Newton from s = 0 (the root itself for a point on the curve, so points near it, the ones contact
        // asks about, converge in a few steps): left of the root it never overshoots, right of it one step lands
        // left; bisection takes over whenever a step leaves the bracket, so it cannot diverge.
        const double r0 = (e0 / e1) * (e0 / e1), n0 = r0 * z0;
        double s_lo = z1 - 1, s_hi = g < 0 ? 0 : robust_length(n0, z1) - 1;
        double s = std::clamp(0.0, s_lo, s_hi);
        for (int i = 0; i < 64; ++i) {
          const double u0 = n0 / (s + r0), u1 = z1 / (s + 1);
          const double gs = u0 * u0 + u1 * u1 - 1;
          if (gs > 0) s_lo = s; else if (gs < 0) s_hi = s; else break;
          const double slope = -2 * (u0 * u0 / (s + r0) + u1 * u1 / (s + 1));
          double next = slope < 0 ? s - gs / slope : 0.5 * (s_lo + s_hi);
          if (!(next > s_lo && next < s_hi)) next = 0.5 * (s_lo + s_hi);
          const bool converged = std::abs(next - s) <= 1e-15 * (1 + std::abs(s));
          s = next;
          if (converged || s_hi - s_lo <= 4e-16 * std::max(1.0, std::abs(s))) break;
        }
        x0 = r0 * y0 / (s + r0);
        x1 = y1 / (s + 1);
      } else {
        x0 = y0;
        x1 = y1;
      }
    } else {
      x0 = 0;
      x1 = e1;
    }
  } else {
    const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
    if (numer0 < denom0) {
      const double xde0 = numer0 / denom0;
      x0 = e0 * xde0;
      x1 = e1 * std::sqrt(std::max(0.0, 1 - xde0 * xde0));
    } else {
      x0 = e0;
      x1 = 0;
    }
  }
  const double d = std::sqrt((x0 - y0) * (x0 - y0) + (x1 - y1) * (x1 - y1));
  Vec2 f = swap ? Vec2(x1, x0) : Vec2(x0, x1);
  if (p.x() < 0) f.x() = -f.x();
  if (p.y() < 0) f.y() = -f.y();
  if (foot) *foot = f;
  return d;
}

Outline::Outline(std::vector<Edge> edges, double offset) : edges_(std::move(edges)), offset_(offset) {
  const std::size_t n = edges_.size();
  if (n == 0) throw ShapeError("outline: no edges");
  double size = 0;
  for (const Edge& e : edges_) {
    if (e.kind != Edge::Kind::kSegment && !(e.rx > 0 && e.ry > 0 && e.sweep != 0 && std::abs(e.sweep) <= kTwoPi + 1e-12))
      throw ShapeError("outline: an arc needs positive semi-axes and a sweep in (0, 2 pi]");
    if (e.kind == Edge::Kind::kSegment && !((e.b - e.a).norm() > 0)) throw ShapeError("outline: a segment of zero length");
    size = std::max({size, e.start_point().norm(), e.centre.norm() + std::max(e.rx, e.ry)});
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Edge& prev = edges_[(i + n - 1) % n];
    const Edge& e = edges_[i];
    if ((prev.end_point() - e.start_point()).norm() > 1e-9 * std::max(size, 1e-3))
      throw ShapeError("outline: edge " + std::to_string(i) + " does not start where edge " +
                       std::to_string((i + n - 1) % n) + " ends");
    const double t_end = prev.kind == Edge::Kind::kSegment ? 1.0 : prev.start + prev.sweep;
    const double t_start = e.kind == Edge::Kind::kSegment ? 0.0 : e.start;
    const Vec2 tin = tangent(prev, t_end), tout = tangent(e, t_start);
    pseudo_normals_.push_back(outward(tin) + outward(tout));
    const double turn = std::atan2(cross(tin, tout), tin.dot(tout));
    if (std::abs(turn) > 1e-9) corners_.push_back({e.start_point(), M_PI - turn, outward(tin), outward(tout)});
  }
  // A loose but safe bound: every edge's farthest reach.
  double reach = 0;
  for (const Edge& e : edges_) {
    reach = std::max({reach, e.start_point().norm(), e.end_point().norm()});
    if (e.kind != Edge::Kind::kSegment) reach = std::max(reach, e.centre.norm() + std::max(e.rx, e.ry));
  }
  bounding_radius_ = reach + std::max(0.0, offset_);
  for (const Edge& e : edges_) {
    EdgeEnds ends;
    ends.start = e.start_point();
    ends.end = e.end_point();
    // Well inside a circular arc, within its half sweep less 1e-6 rad of its middle, the radius's angle is on the
    // arc; well outside, beyond the half sweep and 1e-6 rad, it is off (the margin is far beyond the rounding of the
    // test or of atan2, and clear of the cosine's flat ends).
    const double half = 0.5 * std::abs(e.sweep);
    if (e.kind == Edge::Kind::kCircularArc && half < M_PI) {
      const double middle = e.start + 0.5 * e.sweep;
      ends.middle = Vec2(std::cos(middle), std::sin(middle));
      if (half - 1e-6 > 1e-4) ends.cos_inside = std::cos(half - 1e-6);
      if (half + 1e-6 < M_PI - 1e-4) ends.cos_outside = std::cos(half + 1e-6);
    }
    ends_.push_back(ends);
  }
  circle_ = n == 1 && edges_[0].kind == Edge::Kind::kCircularArc && edges_[0].sweep >= kTwoPi;
  polygon_ = std::all_of(edges_.begin(), edges_.end(), [](const Edge& e) { return e.kind == Edge::Kind::kSegment; });
  convex_ = std::all_of(corners_.begin(), corners_.end(), [](const Corner& c) { return c.interior_angle <= M_PI; }) &&
            std::all_of(edges_.begin(), edges_.end(), [](const Edge& e) { return e.kind == Edge::Kind::kSegment || e.sweep > 0; });
}

OutlineDistance Outline::polygon_distance(const Vec2& p) const {
  // The nearest segment by squared distance, one square root; the side from its normal or its end's pseudo-normal.
  const std::size_t n = edges_.size();
  double best2 = INFINITY;
  std::size_t best_edge = 0;
  double best_t = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Edge& e = edges_[i];
    const double ex = e.b.x() - e.a.x(), ey = e.b.y() - e.a.y();
    const double px = p.x() - e.a.x(), py = p.y() - e.a.y();
    const double t = std::clamp((px * ex + py * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    const double dx = px - t * ex, dy = py - t * ey;
    const double q = dx * dx + dy * dy;
    if (q < best2) {
      best2 = q;
      best_edge = i;
      best_t = t;
    }
  }
  const Edge& e = edges_[best_edge];
  const Vec2 closest = e.a + best_t * (e.b - e.a);
  Vec2 side;
  if (best_t <= 0) {
    side = pseudo_normals_[best_edge];
  } else if (best_t >= 1) {
    side = pseudo_normals_[(best_edge + 1) % n];
  } else {
    side = Vec2(e.b.y() - e.a.y(), e.a.x() - e.b.x());
  }
  const Vec2 away = p - closest;
  const double sign = away.dot(side) < 0 ? -1.0 : 1.0;
  const double d = std::sqrt(best2);
  OutlineDistance out;
  out.distance = sign * d - offset_;
  out.normal = d > 1e-15 ? Vec2(sign * away / d) : Vec2(side.normalized());
  out.closest = closest + offset_ * out.normal;
  return out;
}

Outline Outline::polygon(const std::vector<Vec2>& v) {
  std::vector<Edge> edges;
  for (std::size_t i = 0; i < v.size(); ++i) {
    Edge e;
    e.a = v[i];
    e.b = v[(i + 1) % v.size()];
    edges.push_back(e);
  }
  return Outline(std::move(edges));
}

Outline Outline::from_section(const Section& section) {
  const ShapeSpec& spec = section.spec();
  if (section.is_circle()) {
    Edge e;
    e.kind = Edge::Kind::kCircularArc;
    e.rx = e.ry = section.inscribed_radius();
    e.start = 0;
    e.sweep = kTwoPi;
    return Outline({e});
  }
  if (const auto* ellipse = std::get_if<Ellipse>(&spec)) {
    Edge e;
    e.kind = Edge::Kind::kEllipticalArc;
    e.rx = ellipse->major / 2;
    e.ry = ellipse->minor / 2;
    e.start = 0;
    e.sweep = kTwoPi;
    return Outline({e}, section.offset_distance());
  }
  if (const auto* d = std::get_if<DShape>(&spec)) {
    // The spec's arc centre stays put under offsets; the section's frame is the spec's moved to the centroid.
    const double grow = section.offset_distance();
    const double r = d->width / 2 + grow;
    const double straight = std::max(0.0, d->height - d->width / 2) + grow;
    const Vec2 c = Vec2(0, d->height / 2 - d->width / 2) - section.centroid_offset();
    const Vec2 bl = c + Vec2(-r, -straight), br = c + Vec2(r, -straight);
    const Vec2 tr = c + Vec2(r, 0), tl = c + Vec2(-r, 0);
    std::vector<Edge> edges;
    Edge flat;
    flat.a = bl;
    flat.b = br;
    edges.push_back(flat);
    if (straight > 1e-12 * r) {
      Edge right;
      right.a = br;
      right.b = tr;
      edges.push_back(right);
    }
    Edge arc;
    arc.kind = Edge::Kind::kCircularArc;
    arc.centre = c;
    arc.rx = arc.ry = r;
    arc.start = 0;
    arc.sweep = M_PI;
    edges.push_back(arc);
    if (straight > 1e-12 * r) {
      Edge left;
      left.a = tl;
      left.b = bl;
      edges.push_back(left);
    }
    return Outline(std::move(edges));
  }
  return polygon(section.outline());
}

Outline Outline::mirrored_y(const Vec2& shift) const {
  std::vector<Edge> out;
  const auto mirror = [&](const Vec2& p) -> Vec2 { return Vec2(p.x(), -p.y()) + shift; };
  for (auto it = edges_.rbegin(); it != edges_.rend(); ++it) {
    Edge e = *it;
    if (e.kind == Edge::Kind::kSegment) {
      e.a = mirror(it->b);
      e.b = mirror(it->a);
    } else {
      // (rx cos t, ry sin t) mirrored is the point at -t; the reversed arc runs from -(start + sweep) by sweep.
      e.centre = mirror(it->centre);
      e.start = -(it->start + it->sweep);
    }
    out.push_back(e);
  }
  return Outline(std::move(out), offset_);
}

std::vector<Vec2> Outline::level_points(double level, double spacing, double straight_spacing) const {
  std::vector<Vec2> out;
  const double grow = offset_ + level;
  const double tolerance = 1e-9 * std::max(bounding_radius_, 1e-3);
  auto keep = [&](const Vec2& p) {
    // Off the level set where the grown edges overlap (inside a reflex corner): drop.
    if (std::abs(signed_distance(p) - level) <= tolerance) out.push_back(p);
  };
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    const Edge& e = edges_[i];
    const bool segment = e.kind == Edge::Kind::kSegment;
    const double t0 = segment ? 0.0 : e.start, t1 = segment ? 1.0 : e.start + e.sweep;
    // Length along the grown edge, bounded above by the polygon through 64 points of it.
    double length = 0;
    Vec2 last = e.point(t0) + grow * outward(tangent(e, t0));
    for (int k = 1; k <= 64; ++k) {
      const double t = t0 + (t1 - t0) * k / 64;
      const Vec2 p = e.point(t) + grow * outward(tangent(e, t));
      length += (p - last).norm();
      last = p;
    }
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / (segment ? straight_spacing : spacing))));
    for (int k = 0; k < pieces; ++k) {
      const double t = t0 + (t1 - t0) * k / pieces;
      keep(e.point(t) + grow * outward(tangent(e, t)));
    }
    // The arc of the grown outline round a convex corner at this edge's end.
    const Edge& next = edges_[(i + 1) % edges_.size()];
    const Vec2 n_in = outward(tangent(e, t1));
    const Vec2 n_out = outward(tangent(next, next.kind == Edge::Kind::kSegment ? 0.0 : next.start));
    const double turn = std::atan2(cross(n_in, n_out), n_in.dot(n_out));
    if (grow > 0 && turn > 1e-9) {
      const int arc_pieces = std::max(1, static_cast<int>(std::ceil(grow * turn / spacing)));
      const double a0 = std::atan2(n_in.y(), n_in.x());
      for (int k = 1; k < arc_pieces; ++k) {
        const double a = a0 + turn * k / arc_pieces;
        keep(e.end_point() + grow * Vec2(std::cos(a), std::sin(a)));
      }
    }
  }
  return out;
}

OutlineDistance Outline::distance(const Vec2& p) const {
  if (circle_) {
    const Edge& e = edges_[0];
    const Vec2 q = p - e.centre;
    const double len = q.norm();
    OutlineDistance out;
    out.normal = len > 0 ? Vec2(q / len) : Vec2(Vec2::UnitX());
    out.distance = len - e.rx - offset_;
    out.closest = e.centre + (e.rx + offset_) * out.normal;
    return out;
  }
  if (polygon_) return polygon_distance(p);
  const std::size_t n = edges_.size();
  EdgeFoot best{INFINITY, Vec2::Zero(), Vec2::UnitX(), Foot::kInterior};
  std::size_t best_edge = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const EdgeFoot f = edge_foot(edges_[i], ends_[i], p);
    if (f.distance < best.distance) {
      best = f;
      best_edge = i;
    }
  }
  // The side: the edge's normal in its interior, the angle-weighted pseudo-normal at a junction (exact in 2-D).
  Vec2 side = best.normal;
  if (best.where == Foot::kStart) side = pseudo_normals_[best_edge];
  if (best.where == Foot::kEnd) side = pseudo_normals_[(best_edge + 1) % n];
  const Vec2 away = p - best.closest;
  const double sign = away.dot(side) < 0 ? -1.0 : 1.0;
  OutlineDistance out;
  out.distance = sign * best.distance - offset_;
  out.normal = best.distance > 1e-15 ? Vec2(sign * away / best.distance) : Vec2(side.normalized());
  out.closest = best.closest + offset_ * out.normal;
  return out;
}

}  // namespace armmon::sim::contact
