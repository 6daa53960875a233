// SPDX-License-Identifier: Apache-2.0
#include "sim/shape.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include "sim/geometry_support.h"
#include "sim/polygon_clip.h"
#include "sim/polygon_crossing.h"

namespace armmon::sim {
namespace {

// Relative tolerances, in units of the polygon's size: repeated vertices, collinear corners, symmetry.
constexpr double kRepeatTol = kRoundingTol;
constexpr double kCollinearSinTol = kRoundingTol;
constexpr double kSymmetryTol = 1e-6;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

void require_positive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0) fail(std::string(name) + " must be positive and finite (got " + num(value) + ")");
}

// Outward unit normal of the edge a -> b of a counter-clockwise polygon.
Vec2 outward_normal(const Vec2& a, const Vec2& b) {
  const Vec2 e = (b - a).normalized();
  return {e.y(), -e.x()};
}

double polygon_size(const std::vector<Vec2>& v) {
  Vec2 lo = v[0], hi = v[0];
  for (const Vec2& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

// Throws unless v is a simple (not self-intersecting), counter-clockwise polygon, convex or not, with no repeated
// or collinear vertices. `who` prefixes the message.
void check_polygon(const std::vector<Vec2>& v, const std::string& who) {
  const int n = static_cast<int>(v.size());
  if (n < 3) fail(who + ": needs at least 3 vertices (got " + std::to_string(n) + ")");
  if (n > kMaxPolygonVertices)
    fail(who + ": at most " + std::to_string(kMaxPolygonVertices) + " vertices (got " + std::to_string(n) + ")");
  for (int i = 0; i < n; ++i)
    if (!v[i].allFinite()) fail(who + ": vertex " + std::to_string(i) + " is not finite");
  const double size = polygon_size(v);
  if (!(size > 0)) fail(who + ": all vertices coincide (zero area)");
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    if ((v[j] - v[i]).norm() <= kRepeatTol * size)
      fail(who + ": vertex " + std::to_string(j) + " repeats vertex " + std::to_string(i));
  }
  for (int i = 0; i < n; ++i) {
    const Vec2 in = v[i] - v[(i + n - 1) % n], out = v[(i + 1) % n] - v[i];
    if (std::abs(cross(in, out) / (in.norm() * out.norm())) <= kCollinearSinTol)
      fail(who + ": vertex " + std::to_string(i) + " is collinear with its neighbours (a straight or folded corner)");
  }
  // Edge i runs from vertex i to vertex i + 1. Neighbours share a vertex and, with no folded corner, nothing else.
  if (const auto crossing = first_crossing(v, kRepeatTol * size))
    fail(who + ": edges " + std::to_string(crossing->first) + " and " + std::to_string(crossing->second) + " cross");
  double area = 0;
  for (int i = 0; i < n; ++i) area += cross(v[i], v[(i + 1) % n]) / 2;
  if (area < 0) fail(who + ": vertices run clockwise; give them counter-clockwise");
}

// True when every corner of the counter-clockwise simple polygon v turns left.
bool polygon_is_convex(const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i)
    if (cross(v[i] - v[(i + n - 1) % n], v[(i + 1) % n] - v[i]) < 0) return false;
  return true;
}

// The convex hull's vertices (counter-clockwise, Andrew's monotone chain), collinear points dropped.
std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// Distance from p to a simple polygon's boundary (unsigned) and whether p is inside (crossing number).
double polygon_boundary_distance(const std::vector<Vec2>& v, const Vec2& p, bool* inside) {
  const std::size_t n = v.size();
  double best = INFINITY;
  bool in = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = v[j];
    const Vec2& b = v[i];
    const Vec2 e = b - a;
    const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - a - t * e).norm());
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) * e.x() / e.y()) in = !in;
  }
  *inside = in;
  return best;
}

// Integrals over a counter-clockwise polygon about the origin: area, first and second moments.
struct RawMoments {
  double area = 0, x = 0, y = 0, xx = 0, yy = 0, xy = 0;
};
RawMoments polygon_moments(const std::vector<Vec2>& v) {
  RawMoments m;
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % n];
    const double c = cross(a, b);
    m.area += c / 2;
    m.x += (a.x() + b.x()) * c / 6;
    m.y += (a.y() + b.y()) * c / 6;
    m.xx += (a.x() * a.x() + a.x() * b.x() + b.x() * b.x()) * c / 12;
    m.yy += (a.y() * a.y() + a.y() * b.y() + b.y() * b.y()) * c / 12;
    m.xy += (a.x() * b.y() + 2 * a.x() * a.y() + 2 * b.x() * b.y() + b.x() * a.y()) * c / 24;
  }
  return m;
}

Vec2 polygon_centroid(const std::vector<Vec2>& v) {
  const RawMoments m = polygon_moments(v);
  return {m.x / m.area, m.y / m.area};
}

// Each edge line of a counter-clockwise polygon moved outward by d, corners mitered.
std::vector<Vec2> miter_offset(const std::vector<Vec2>& v, double d) {
  const std::size_t n = v.size();
  std::vector<Vec2> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 na = outward_normal(v[(i + n - 1) % n], v[i]);
    const Vec2 nb = outward_normal(v[i], v[(i + 1) % n]);
    // The point on both moved lines: x - v = k (na + nb) with k (1 + na.nb) = d.
    out[i] = v[i] + d * (na + nb) / (1 + na.dot(nb));
  }
  return out;
}

// Robust distance from (y0, y1), y0, y1 >= 0, to the ellipse with semi-axes e0 >= e1 > 0 (Eberly,
// "Distance from a point to an ellipse", 2013): bisection on the Lagrange parameter.
double ellipse_root(double r0, double z0, double z1, double g) {
  const double n0 = r0 * z0;
  double s0 = z1 - 1, s1 = g < 0 ? 0 : std::hypot(n0, z1) - 1, s = 0;
  for (int i = 0; i < 2100; ++i) {
    s = (s0 + s1) / 2;
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0), ratio1 = z1 / (s + 1);
    g = ratio0 * ratio0 + ratio1 * ratio1 - 1;
    if (g > 0)
      s0 = s;
    else if (g < 0)
      s1 = s;
    else
      break;
  }
  return s;
}
double ellipse_distance(double e0, double e1, double y0, double y1) {
  if (y1 > 0) {
    if (y0 > 0) {
      const double z0 = y0 / e0, z1 = y1 / e1, g = z0 * z0 + z1 * z1 - 1;
      if (g == 0) return 0;
      const double r0 = (e0 / e1) * (e0 / e1);
      const double s = ellipse_root(r0, z0, z1, g);
      return std::hypot(r0 * y0 / (s + r0) - y0, y1 / (s + 1) - y1);
    }
    return std::abs(y1 - e1);
  }
  const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    return std::hypot(e0 * xde0 - y0, e1 * std::sqrt(1 - xde0 * xde0));
  }
  return std::abs(y0 - e0);
}

// Point and outward unit normal of the ellipse (semi-axes a, b) at parameter t.
void ellipse_point(double a, double b, double t, Vec2* point, Vec2* normal) {
  const double c = std::cos(t), s = std::sin(t);
  *point = {a * c, b * s};
  *normal = Vec2(b * c, a * s).normalized();
}

double ellipse_perimeter(double a, double b) {
  // The trapezoid rule converges spectrally on a smooth periodic integrand.
  constexpr int kSamples = 4096;
  double sum = 0;
  for (int k = 0; k < kSamples; ++k) {
    const double t = 2 * kPi * k / kSamples;
    sum += std::hypot(a * std::sin(t), b * std::cos(t));
  }
  return sum * 2 * kPi / kSamples;
}

// A D's area (m^2) and its centroid's height above the arc's centre (m): a rectangle 2r x h under a half
// disc of radius r (first moments: -r h^2 for the rectangle, 2 r^3 / 3 for the half disc).
double d_area(double r, double h) { return 2 * r * h + kPi * r * r / 2; }
double d_centroid_height(double r, double h) { return (2 * r * r * r / 3 - r * h * h) / d_area(r, h); }

// Distance from p to the segment a-b.
double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double t = e.squaredNorm() > 0 ? std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - a - t * e).norm();
}

// Chords of a D's half-circle arc when a full circle would get curve_segments.
int d_arc_segments(int curve_segments) { return std::max(2, (curve_segments + 1) / 2); }

// Intersection of the lines na.x = ha and nb.x = hb (not parallel).
Vec2 intersect_lines(const Vec2& na, double ha, const Vec2& nb, double hb) {
  const double det = cross(na, nb);
  return {(ha * nb.y() - hb * na.y()) / det, (na.x() * hb - nb.x() * ha) / det};
}

// The largest circle inside a simple non-convex polygon. Its centre is equidistant from three features (edge lines
// and reflex vertices; a convex vertex is never the nearest boundary point of an inside point) or lies on a
// family of such points with the same radius (parallel walls). A grid finds the basins (the distance is
// 1-Lipschitz, so the global maximum lies within a cell of a grid point that is within a cell diagonal of the best
// sample), then every triple of the features nearest each candidate is solved exactly and the solutions are
// checked against the true distance: the result is always a radius that fits, exact when the triple is found.
double nonconvex_inscribed_radius(const std::vector<Vec2>& v) {
  const int n = static_cast<int>(v.size());
  struct Feature {
    bool point;
    Vec2 a;       // the point, or a point on the line
    Vec2 normal;  // the line's inward unit normal
  };
  std::vector<Feature> features;
  for (int i = 0; i < n; ++i) {
    const Vec2 &a = v[i], &b = v[(i + 1) % n];
    const Vec2 t = (b - a).normalized();
    features.push_back({false, a, Vec2(-t.y(), t.x())});
    if (cross(a - v[(i + n - 1) % n], b - a) < 0) features.push_back({true, a, Vec2::Zero()});
  }
  auto depth = [&](const Vec2& p) {
    bool inside = false;
    const double d = polygon_boundary_distance(v, p, &inside);
    return inside ? d : -d;
  };
  auto feature_distance = [&](const Feature& f, const Vec2& p) {
    return f.point ? (p - f.a).norm() : std::abs(f.normal.dot(p - f.a));
  };
  Vec2 lo = v[0], hi = v[0];
  for (const Vec2& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  constexpr int kGrid = 48;
  const Vec2 step = (hi - lo) / kGrid;
  struct Sample {
    Vec2 p;
    double r;
  };
  std::vector<Sample> samples;
  double best = 0;
  for (int ix = 0; ix < kGrid; ++ix)
    for (int iy = 0; iy < kGrid; ++iy) {
      const Vec2 p = lo + Vec2((ix + 0.5) * step.x(), (iy + 0.5) * step.y());
      const double r = depth(p);
      if (r > 0) samples.push_back({p, r});
      best = std::max(best, r);
    }
  const double cell = step.norm();
  std::sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.r > b.r; });
  double answer = best;
  auto consider = [&](const Vec2& p) {
    if (p.allFinite()) answer = std::max(answer, depth(p));
  };
  // The points origin + t dir with qa t^2 + qb t + qc = 0 (the linear root when qa vanishes).
  auto consider_roots = [&](const Vec2& origin, const Vec2& dir, double qa, double qb, double qc) {
    if (std::abs(qa) < 1e-12) {
      if (qb != 0) consider(origin - qc / qb * dir);
      return;
    }
    const double disc = qb * qb - 4 * qa * qc;
    if (disc < 0) return;
    for (double sign : {-1.0, 1.0}) consider(origin + (-qb + sign * std::sqrt(disc)) / (2 * qa) * dir);
  };
  const std::size_t kCandidates = 24, kNearest = 9;
  std::vector<std::pair<double, int>> near(features.size());
  for (std::size_t c = 0; c < samples.size() && c < kCandidates && samples[c].r >= best - cell; ++c) {
    const Vec2 q = samples[c].p;
    for (std::size_t k = 0; k < features.size(); ++k) near[k] = {feature_distance(features[k], q), static_cast<int>(k)};
    const std::size_t m = std::min(kNearest, near.size());
    std::partial_sort(near.begin(), near.begin() + static_cast<long>(m), near.end());
    for (std::size_t i = 0; i < m; ++i)
      for (std::size_t j = i + 1; j < m; ++j)
        for (std::size_t k = j + 1; k < m; ++k) {
          std::array<const Feature*, 3> f = {&features[near[i].second], &features[near[j].second],
                                             &features[near[k].second]};
          std::sort(f.begin(), f.end(), [](const Feature* x, const Feature* y) { return x->point < y->point; });
          const int points = f[0]->point + f[1]->point + f[2]->point;
          if (points == 0) {
            // n_i.(p - a_i) = r for the three lines.
            Eigen::Matrix3d A;
            Eigen::Vector3d rhs;
            for (int r = 0; r < 3; ++r) {
              A.row(r) << f[r]->normal.x(), f[r]->normal.y(), -1;
              rhs[r] = f[r]->normal.dot(f[r]->a);
            }
            if (std::abs(A.determinant()) < 1e-12) continue;
            const Eigen::Vector3d x = A.partialPivLu().solve(rhs);
            consider(x.head<2>());
          } else if (points == 1) {
            // Two lines give p(r) = base + r dir; then |p(r) - v| = r.
            Eigen::Matrix2d N;
            N << f[0]->normal.x(), f[0]->normal.y(), f[1]->normal.x(), f[1]->normal.y();
            if (std::abs(N.determinant()) < 1e-12) continue;
            const Eigen::Matrix2d Ni = N.inverse();
            const Vec2 base = Ni * Vec2(f[0]->normal.dot(f[0]->a), f[1]->normal.dot(f[1]->a)), dir = Ni * Vec2(1, 1);
            const Vec2 w = base - f[2]->a;
            consider_roots(base, dir, dir.squaredNorm() - 1, 2 * w.dot(dir), w.squaredNorm());
          } else if (points == 2) {
            // On the two points' bisector m + t u, at distance r from both and from the line.
            const Vec2 m = (f[1]->a + f[2]->a) / 2, e = f[2]->a - f[1]->a;
            const Vec2 u = Vec2(-e.y(), e.x()).normalized();
            const double half = e.norm() / 2;
            // r = n.(m - a) + t n.u =: r0 + t k; r^2 = half^2 + t^2.
            const double r0 = f[0]->normal.dot(m - f[0]->a), k = f[0]->normal.dot(u);
            consider_roots(m, u, k * k - 1, 2 * r0 * k, r0 * r0 - half * half);
          } else {
            // The circumcentre of three reflex vertices.
            const Vec2 b = f[1]->a - f[0]->a, c = f[2]->a - f[0]->a;
            const double d = 2 * cross(b, c);
            if (std::abs(d) < 1e-18) continue;
            consider(f[0]->a + Vec2(c.y() * b.squaredNorm() - b.y() * c.squaredNorm(),
                                    b.x() * c.squaredNorm() - c.x() * b.squaredNorm()) / d);
          }
        }
  }
  return answer;
}

}  // namespace

Section Section::make(const ShapeSpec& spec) {
  Section s;
  s.spec_ = spec;
  if (const auto* c = std::get_if<Circle>(&spec)) {
    require_positive("circle.diameter", c->diameter);
    s.kind_ = Kind::kCircle;
    s.radius_ = c->diameter / 2;
  } else if (const auto* e = std::get_if<Ellipse>(&spec)) {
    require_positive("ellipse.major", e->major);
    require_positive("ellipse.minor", e->minor);
    if (e->minor > e->major)
      fail("ellipse.minor (" + num(e->minor) + ") must not exceed ellipse.major (" + num(e->major) +
           "): the major axis lies along x");
    if (e->minor == e->major) {
      s.kind_ = Kind::kCircle;
      s.radius_ = e->major / 2;
    } else {
      s.kind_ = Kind::kEllipse;
      s.semi_major_ = e->major / 2;
      s.semi_minor_ = e->minor / 2;
    }
  } else if (const auto* r = std::get_if<Rectangle>(&spec)) {
    require_positive("rectangle.width", r->width);
    require_positive("rectangle.height", r->height);
    const double x = r->width / 2, y = r->height / 2;
    s.vertices_ = {{-x, -y}, {x, -y}, {x, y}, {-x, y}};
  } else if (const auto* p = std::get_if<RegularPolygon>(&spec)) {
    if (p->sides < 3) fail("regular_polygon.sides must be at least 3 (got " + std::to_string(p->sides) + ")");
    if (p->sides > kMaxPolygonVertices)
      fail("regular_polygon.sides must be at most " + std::to_string(kMaxPolygonVertices) + " (got " +
           std::to_string(p->sides) + ")");
    require_positive("regular_polygon.circumscribed_diameter", p->circumscribed_diameter);
    const double radius = p->circumscribed_diameter / 2;
    for (int k = 0; k < p->sides; ++k) {
      const double a = 2 * kPi * k / p->sides;
      s.vertices_.emplace_back(radius * std::cos(a), radius * std::sin(a));
    }
  } else if (const auto* d = std::get_if<DShape>(&spec)) {
    require_positive("d.width", d->width);
    require_positive("d.height", d->height);
    const double r = d->width / 2, h = d->height - r;
    if (h < -kRepeatTol * d->height)
      fail("d.height (" + num(d->height) + ") must be at least d.width/2 (" + num(r) +
           "): a D is a half disc on a rectangle (height - width/2 tall)");
    s.kind_ = Kind::kD;
    s.radius_ = r;
    s.straight_ = h <= kRepeatTol * d->height ? 0.0 : h;  // a half disc: no straight sides
    s.place_d();
  } else {
    const auto& poly = std::get<Polygon>(spec);
    check_polygon(poly.vertices, "polygon");
    s.convex_ = polygon_is_convex(poly.vertices);
    s.centroid_ = polygon_centroid(poly.vertices);
    for (const Vec2& v : poly.vertices) s.vertices_.push_back(v - s.centroid_);
  }
  return s;
}

void Section::place_d() {
  // The arc's centre stays at (0, height/2 - width/2) of the spec under offsets; the centroid is above it
  // by d_centroid_height (negative: below).
  const auto& d = std::get<DShape>(spec_);
  const Vec2 centre_in_spec(0, d.height / 2 - d.width / 2);
  centroid_ = centre_in_spec + Vec2(0, d_centroid_height(radius_, straight_));
  arc_centre_ = centre_in_spec - centroid_;
}

std::vector<Corner> Section::corners() const {
  std::vector<Corner> out;
  if (kind_ == Kind::kD) {
    const Vec2& c = arc_centre_;
    out.push_back({c + Vec2(-radius_, -straight_), kPi / 2, 0});
    out.push_back({c + Vec2(radius_, -straight_), kPi / 2, 1});
  } else if (kind_ == Kind::kPolygon) {
    const int n = static_cast<int>(vertices_.size());
    for (int i = 0; i < n; ++i) {
      const Vec2 in = vertices_[i] - vertices_[(i + n - 1) % n], out_edge = vertices_[(i + 1) % n] - vertices_[i];
      out.push_back({vertices_[i], kPi - std::atan2(cross(in, out_edge), in.dot(out_edge)), i});
    }
  }
  return out;
}

double Section::min_curvature_radius() const {
  switch (kind_) {
    case Kind::kCircle:
    case Kind::kD:
      return radius_;
    case Kind::kEllipse:
      // rho(t) = (a^2 sin^2 t + b^2 cos^2 t)^(3/2) / (a b), least at t = 0, pi; a parallel curve adds the offset.
      return semi_minor_ * semi_minor_ / semi_major_ + offset_;
    case Kind::kPolygon:
      break;
  }
  return INFINITY;
}

std::vector<Eigen::Vector2d> Section::outline(int curve_segments) const {
  if (kind_ == Kind::kPolygon) return vertices_;
  if (curve_segments < 3) fail("outline: curve_segments must be at least 3 (got " + std::to_string(curve_segments) + ")");
  std::vector<Vec2> out;
  if (kind_ == Kind::kD) {
    const Vec2& c = arc_centre_;
    const int m = d_arc_segments(curve_segments);
    out.push_back(c + Vec2(-radius_, -straight_));
    out.push_back(c + Vec2(radius_, -straight_));
    for (int k = 0; k <= m; ++k) {
      if (straight_ == 0 && (k == 0 || k == m)) continue;  // a half disc: the arc ends on the corners
      const double t = kPi * k / m;
      const Vec2 u = k == 0 ? Vec2(1, 0) : k == m ? Vec2(-1, 0) : Vec2(std::cos(t), std::sin(t));
      out.push_back(c + radius_ * u);
    }
    return out;
  }
  out.reserve(curve_segments);
  for (int k = 0; k < curve_segments; ++k) {
    const double t = 2 * kPi * k / curve_segments;
    if (kind_ == Kind::kCircle) {
      out.emplace_back(radius_ * std::cos(t), radius_ * std::sin(t));
    } else {
      Vec2 p, n;
      ellipse_point(semi_major_, semi_minor_, t, &p, &n);
      out.push_back(p + offset_ * n);
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> Section::circumscribed_outline(int curve_segments) const {
  if (kind_ == Kind::kPolygon) return vertices_;
  if (curve_segments < 3)
    fail("circumscribed_outline: curve_segments must be at least 3 (got " + std::to_string(curve_segments) + ")");
  if (kind_ == Kind::kD) {
    // Tangent lines at k pi / m, k = 0..m (k = 0, m: the straight sides' lines) meet at (k + 1/2) pi / m.
    const Vec2& c = arc_centre_;
    const int m = d_arc_segments(curve_segments);
    const double reach = radius_ / std::cos(kPi / (2 * m));
    std::vector<Vec2> out = {c + Vec2(-radius_, -straight_), c + Vec2(radius_, -straight_)};
    for (int k = 0; k < m; ++k) {
      const double t = kPi * (k + 0.5) / m;
      out.push_back(c + reach * Vec2(std::cos(t), std::sin(t)));
    }
    return out;
  }
  // Tangent lines half a step either side of each vertex's parameter; vertex k is where two meet.
  std::vector<Vec2> normals(curve_segments);
  std::vector<double> heights(curve_segments);
  for (int k = 0; k < curve_segments; ++k) {
    const double t = 2 * kPi * (k + 0.5) / curve_segments;
    Vec2 p, n;
    if (kind_ == Kind::kCircle) {
      n = {std::cos(t), std::sin(t)};
      p = radius_ * n;
    } else {
      ellipse_point(semi_major_, semi_minor_, t, &p, &n);
      p += offset_ * n;
    }
    normals[k] = n;
    heights[k] = n.dot(p);
  }
  std::vector<Vec2> out(curve_segments);
  for (int k = 0; k < curve_segments; ++k) {
    const int before = (k + curve_segments - 1) % curve_segments;
    out[k] = intersect_lines(normals[before], heights[before], normals[k], heights[k]);
  }
  return out;
}

Section Section::offset(double distance) const {
  if (!std::isfinite(distance)) fail("offset: distance must be finite (got " + num(distance) + ")");
  Section s = *this;
  s.offset_ = offset_ + distance;
  if (kind_ == Kind::kCircle) {
    s.radius_ = radius_ + distance;
    if (!(s.radius_ > 0))
      fail("offset: shrinking the circle (radius " + num(radius_) + " m) by " + num(-distance) + " m leaves nothing");
  } else if (kind_ == Kind::kEllipse) {
    const double min_curvature_radius = semi_minor_ * semi_minor_ / semi_major_;
    if (!(s.offset_ > -min_curvature_radius))
      fail("offset: shrinking the ellipse by " + num(-s.offset_) + " m reaches its smallest radius of curvature (" +
           num(min_curvature_radius) + " m); the parallel curve would have cusps");
  } else if (kind_ == Kind::kD) {
    // The arc keeps its centre; the flat side and the straight sides move out by distance (mitered corners).
    const double size = 2 * radius_ + straight_;
    s.radius_ = radius_ + distance;
    s.straight_ = straight_ + distance;
    if (!(s.radius_ > kRepeatTol * size))
      fail("offset: shrinking the D (arc radius " + num(radius_) + " m) by " + num(-distance) + " m leaves nothing");
    if (!(s.straight_ >= -kRepeatTol * size))
      fail("offset: shrinking the D by " + num(-distance) + " m removes its straight sides (" + num(straight_) +
           " m long); it would no longer be a half disc on a rectangle");
    if (s.straight_ <= kRepeatTol * size) s.straight_ = 0;
    s.place_d();
  } else {
    std::vector<Vec2> moved = miter_offset(vertices_, distance);
    const std::size_t n = moved.size();
    const double size = polygon_size(vertices_);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 along = (vertices_[(i + 1) % n] - vertices_[i]).normalized();
      if (!((moved[(i + 1) % n] - moved[i]).dot(along) > kRepeatTol * size))
        fail(std::string("offset: ") + (distance < 0 ? "shrinking by " : "growing by ") + num(std::abs(distance)) +
             " m removes edge " + std::to_string(i) +
             " (the section is too small for it)");
    }
    // A mitered offset keeps each corner's turn; growing a non-convex outline can still close a gap (a U's slot)
    // and shrinking one can cut an arm through.
    try {
      check_polygon(moved, "offset");
    } catch (const ShapeError& e) {
      fail("offset: by " + num(distance) + " m the outline would cross itself (" + e.what() + ")");
    }
    const Vec2 c = polygon_centroid(moved);
    s.centroid_ = centroid_ + c;
    for (Vec2& v : moved) v -= c;
    s.vertices_ = std::move(moved);
    s.convex_ = polygon_is_convex(s.vertices_);
  }
  return s;
}

double Section::inscribed_radius() const {
  if (kind_ == Kind::kCircle) return radius_;
  if (kind_ == Kind::kEllipse) return semi_minor_ + offset_;  // the ellipse's minor semi-axis, offset
  // A D: the arc's full circle when the straight sides are at least the radius, else the circle touching
  // the flat side and the arc (half the height).
  if (kind_ == Kind::kD) return straight_ >= radius_ ? radius_ : (radius_ + straight_) / 2;
  if (!convex_) return nonconvex_inscribed_radius(vertices_);
  // Bisection on d: the edges moved in by d still enclose something iff d < inscribed radius.
  const std::size_t n = vertices_.size();
  std::vector<Vec2> normals(n);
  std::vector<double> heights(n);
  for (std::size_t i = 0; i < n; ++i) {
    normals[i] = outward_normal(vertices_[i], vertices_[(i + 1) % n]);
    heights[i] = normals[i].dot(vertices_[i]);
  }
  double lo = 0, hi = min_width() / 2 * (1 + kRoundingTol);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double mid = (lo + hi) / 2;
    if (mid == lo || mid == hi) break;
    std::vector<Vec2> region = vertices_;
    for (std::size_t i = 0; i < n && !region.empty(); ++i) region = clip_half_plane(region, normals[i], heights[i] - mid);
    (region.empty() ? hi : lo) = mid;
  }
  return lo;
}

double Section::circumradius() const {
  if (kind_ == Kind::kCircle) return radius_;
  if (kind_ == Kind::kEllipse) return semi_major_ + offset_;
  if (kind_ == Kind::kD) {
    // The corners, or the arc's farthest point: its top if the arc's centre is above the centroid, else its ends.
    const double cy = arc_centre_.y();
    const double corner = Vec2(radius_, cy - straight_).norm();
    return std::max(corner, cy > 0 ? cy + radius_ : std::hypot(cy, radius_));
  }
  double r = 0;
  for (const Vec2& v : vertices_) r = std::max(r, v.norm());
  return r;
}

double Section::area() const {
  if (kind_ == Kind::kCircle) return kPi * radius_ * radius_;
  if (kind_ == Kind::kEllipse) {
    // Steiner's formula for a parallel body: exact while the offset curve is smooth.
    return kPi * semi_major_ * semi_minor_ + ellipse_perimeter(semi_major_, semi_minor_) * offset_ +
           kPi * offset_ * offset_;
  }
  if (kind_ == Kind::kD) return d_area(radius_, straight_);
  return polygon_moments(vertices_).area;
}

AreaMoments Section::area_moments() const {
  AreaMoments m;
  m.area = area();
  if (kind_ == Kind::kCircle) {
    m.xx = m.yy = kPi * std::pow(radius_, 4) / 4;
  } else if (kind_ == Kind::kEllipse) {
    // Inscribed polygons err by c/N^2 + O(1/N^4): Richardson extrapolation removes the leading term.
    const RawMoments coarse = polygon_moments(outline(1024));
    const RawMoments fine = polygon_moments(outline(2048));
    m.xx = (4 * fine.xx - coarse.xx) / 3;
    m.yy = (4 * fine.yy - coarse.yy) / 3;
  } else if (kind_ == Kind::kD) {
    // About the arc's centre: the rectangle [-r, r] x [-h, 0] and the upper half disc; then to the centroid.
    const double r = radius_, h = straight_;
    m.xx = 2 * r * r * r * h / 3 + kPi * std::pow(r, 4) / 8;
    const double yy_centre = 2 * r * h * h * h / 3 + kPi * std::pow(r, 4) / 8;
    const double ybar = d_centroid_height(r, h);
    m.yy = yy_centre - m.area * ybar * ybar;
  } else {
    const RawMoments raw = polygon_moments(vertices_);  // about the centroid: vertices are centred
    m.xx = raw.xx;
    m.yy = raw.yy;
    m.xy = raw.xy;
  }
  return m;
}

double Section::min_width() const {
  if (kind_ == Kind::kCircle) return 2 * radius_;
  if (kind_ == Kind::kEllipse) return 2 * (semi_minor_ + offset_);
  // A D's width at angle phi from +x is r + r |cos phi| + h |sin phi|: least across (2r) or up (r + h).
  if (kind_ == Kind::kD) return std::min(2 * radius_, radius_ + straight_);
  // A convex polygon's narrowest caliper has one jaw flush with an edge; a non-convex one's is its hull's.
  const std::vector<Vec2> hull = convex_ ? vertices_ : convex_hull(vertices_);
  const std::size_t n = hull.size();
  double width = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 normal = outward_normal(hull[i], hull[(i + 1) % n]);
    double depth = 0;
    for (const Vec2& v : hull) depth = std::max(depth, normal.dot(hull[i] - v));
    width = std::min(width, depth);
  }
  return width;
}

double Section::symmetry_angle() const {
  if (kind_ == Kind::kCircle) return 0;
  if (kind_ == Kind::kEllipse) return kPi;
  if (kind_ == Kind::kD) return 2 * kPi;  // a mirror symmetry only
  // A rotation by 2 pi / k maps vertex i to vertex i + n / k (it keeps the cyclic order).
  const int n = static_cast<int>(vertices_.size());
  const double tolerance = kSymmetryTol * polygon_size(vertices_);
  for (int k = n; k >= 2; --k) {
    if (n % k != 0) continue;
    const Eigen::Rotation2Dd rotation(2 * kPi / k);
    bool maps = true;
    for (int i = 0; i < n && maps; ++i) maps = (rotation * vertices_[i] - vertices_[(i + n / k) % n]).norm() <= tolerance;
    if (maps) return 2 * kPi / k;
  }
  return 2 * kPi;
}

bool Section::contains(const Eigen::Vector2d& p, double tolerance) const { return boundary_distance(p) <= tolerance; }

double Section::boundary_distance(const Eigen::Vector2d& p) const {
  if (kind_ == Kind::kCircle) return p.norm() - radius_;
  if (kind_ == Kind::kEllipse) {
    // A parallel body's signed distance is the ellipse's minus the offset (exact for both signs while
    // the offset stays below the smallest radius of curvature).
    const double x = std::abs(p.x()), y = std::abs(p.y());
    const double a = semi_major_, b = semi_minor_;
    const double d = ellipse_distance(a, b, x, y);
    const bool inside = (x / a) * (x / a) + (y / b) * (y / b) < 1;
    return (inside ? -d : d) - offset_;
  }
  if (kind_ == Kind::kD) {
    // In the arc's frame: the flat side, the two straight sides and the arc (or its ends, below its centre).
    const Vec2 q = p - arc_centre_;
    const double r = radius_, h = straight_;
    const bool inside = std::abs(q.x()) <= r && q.y() >= -h && (q.y() <= 0 || q.norm() <= r);
    const Vec2 bl(-r, -h), br(r, -h), tl(-r, 0), tr(r, 0);
    double d = std::min({segment_distance(q, bl, br), segment_distance(q, br, tr), segment_distance(q, tl, bl)});
    d = std::min(d, q.y() >= 0 ? std::abs(q.norm() - r) : std::min((q - tr).norm(), (q - tl).norm()));
    return inside ? -d : d;
  }
  if (!convex_) {
    bool inside = false;
    const double d = polygon_boundary_distance(vertices_, p, &inside);
    return inside ? -d : d;
  }
  const std::size_t n = vertices_.size();
  double worst = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 normal = outward_normal(vertices_[i], vertices_[(i + 1) % n]);
    worst = std::max(worst, normal.dot(p - vertices_[i]));
  }
  if (worst <= 0) return worst;  // inside a convex polygon the nearest edge line is the nearest edge
  double best = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices_[i];
    const Vec2 e = vertices_[(i + 1) % n] - a;
    const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - a - t * e).norm());
  }
  return best;
}

}  // namespace armmon::sim

namespace armmon::sim {

std::vector<Eigen::Vector2d> Section::hull_outline(int curve_segments) const {
  if (kind_ == Kind::kPolygon && !convex_) return convex_hull(vertices_);
  return outline(curve_segments);
}

}  // namespace armmon::sim
