// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/thread_profile.h"

#include <algorithm>
#include <cmath>

namespace armmon::sim::contact {
namespace {

const double kSqrt3 = std::sqrt(3.0);

}  // namespace

double ThreadProfile::depth() const { return 5 * kSqrt3 / 16 * pitch; }

double ThreadProfile::wave(double s) const {
  const double u = std::abs(s - pitch * std::round(s / pitch));  // [0, pitch/2]
  const double crest = pitch / 16, root = 3 * pitch / 8;
  if (u <= crest) return major_radius;
  if (u >= root) return major_radius - depth();
  return major_radius - (u - crest) * kSqrt3;
}

double ThreadProfile::phase_at(const Eigen::Vector3d& p) const {
  const double theta = std::atan2(p.y(), p.x());
  const double s = p.z() - pitch * (theta - phase) / (2 * M_PI);
  return s - pitch * std::floor(s / pitch + 0.5);
}

double ThreadProfile::flank_phase(double rho, int sign) const {
  const double s = pitch / 16 + (major_radius - rho) / kSqrt3;
  return sign < 0 ? -s : s;
}

Eigen::Vector3d ThreadProfile::point(double rho, double s, double z) const {
  const double theta = phase + 2 * M_PI * (z - s) / pitch;
  return Eigen::Vector3d(rho * std::cos(theta), rho * std::sin(theta), z);
}

double ThreadProfile::distance(const Eigen::Vector3d& p, Eigen::Vector3d* normal) const {
  const double r = std::hypot(p.x(), p.y());
  const double s = phase_at(p);
  const double P = pitch, Ra = major_radius, Rm = major_radius - depth();
  // The wave over [-P, P] as its vertices (s, r): the nearest point of the 2-D curve to (s, r) with s in
  // [-P/2, P/2) lies there (a point beyond a neighbouring period's crest is nearer that crest's copy here).
  const double c = P / 16, f = 3 * P / 8;
  const double S[] = {-P - c, -P + c, -P + f, -f, -c, c, f, P - f, P - c, P + c};
  const double R[] = {Ra, Ra, Rm, Rm, Ra, Ra, Rm, Rm, Ra, Ra};
  double best = INFINITY, gs = 0, gr = 1;
  for (int i = 0; i + 1 < 10; ++i) {
    const double as = S[i], ar = R[i], bs = S[i + 1], br = R[i + 1];
    const double ds = bs - as, dr = br - ar, len2 = ds * ds + dr * dr;
    const double t = std::clamp(((s - as) * ds + (r - ar) * dr) / len2, 0.0, 1.0);
    const double es = s - (as + t * ds), er = r - (ar + t * dr), d = std::hypot(es, er);
    if (d < best) {
      best = d;
      if (d > 1e-15) {
        gs = es / d;
        gr = er / d;
      } else {  // on the segment: its normal, pointing to larger r
        const double l = std::sqrt(len2);
        gs = -dr / l;
        gr = ds / l;
        if (gr < 0) gs = -gs, gr = -gr;
      }
    }
  }
  const double sign = r >= wave(s) ? 1.0 : -1.0;
  // Outside, the gradient points away from the foot; inside, (p - foot) points into the solid: flip it.
  if (sign < 0 && best > 1e-15) gs = -gs, gr = -gr;
  const double k = P / (2 * M_PI * std::max(r, 0.25 * Rm));
  const double norm = std::sqrt(gr * gr + gs * gs * (1 + k * k));
  if (normal) {
    const double ux = r > 1e-15 ? p.x() / r : 1, uy = r > 1e-15 ? p.y() / r : 0;  // e_r; e_theta = (-uy, ux)
    *normal = Eigen::Vector3d(gr * ux + gs * k * uy, gr * uy - gs * k * ux, gs) / norm;
  }
  return sign * best / norm;
}

}  // namespace armmon::sim::contact
