// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/threaded_peg.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/contact/profile.h"
#include "sim/contact/threaded_hole.h"

namespace armmon::sim::contact {

double threaded_peg_distance(const PegThread& t, const Eigen::Vector3d& p, Eigen::Vector3d* normal) {
  const double r = std::hypot(p.x(), p.y()), z = p.z();
  const double ux = r > 1e-15 ? p.x() / r : 1, uy = r > 1e-15 ? p.y() / r : 0;
  // The threaded end: the largest of the wave's, the tip face's, the cone's and its top cap's distances.
  Eigen::Vector3d n_wave;
  double end = t.wave.distance(p, normal ? &n_wave : nullptr);
  int piece = 0;
  if (z > end) end = z, piece = 1;
  const double cone = (r - t.tip_radius + z) / std::sqrt(2.0);
  if (cone > end) end = cone, piece = 2;
  if (-t.length - z > end) end = -t.length - z, piece = 3;
  // The shank, as a plain peg with no chamfer whose tip face is the shoulder.
  const ProfileDistance shank = peg_profile(t.shank_radius - r, z + t.length, t.peg_length - t.length, 0);
  if (shank.distance < end) {
    if (normal) *normal = Eigen::Vector3d(-shank.gradient.x() * ux, -shank.gradient.x() * uy, shank.gradient.y());
    return shank.distance;
  }
  if (normal) {
    switch (piece) {
      case 0: *normal = n_wave; break;
      case 1: *normal = Eigen::Vector3d(0, 0, 1); break;
      case 2: *normal = Eigen::Vector3d(ux, uy, 1) / std::sqrt(2.0); break;
      default: *normal = Eigen::Vector3d(0, 0, -1); break;
    }
  }
  return end;
}

PegSamples sample_threaded_peg(const PegThread& t, double spacing, double straight_spacing) {
  PegSamples out;
  out.spacing = spacing;
  out.straight_spacing = straight_spacing;
  const ThreadProfile& w = t.wave;
  const double P = w.pitch, Ra = w.major_radius, Rm = w.minor_radius(), L = t.length;
  struct Curve {
    std::vector<Eigen::Vector3d> points;
    bool closed;
  };
  std::vector<Curve> curves;
  // The crest (centred on s = 0, P/8 wide): its two helical edges from the shoulder to the tip.
  const double lead = P / (2 * M_PI);
  for (double s : {-P / 16, P / 16}) {
    Curve helix{{}, false};
    const double dz = lead * spacing / std::hypot(Ra, lead);
    const int n = static_cast<int>(std::ceil(L / dz));
    for (int i = 0; i <= n; ++i) helix.points.push_back(w.point(Ra, s, -L + L * i / n));
    curves.push_back(std::move(helix));
  }
  // The tip cone r = tip_radius - z across the flanks (at radius rho, z = tip_radius - rho) and the crest.
  for (int sign : {-1, 1}) {
    Curve curve{{}, false};
    const double s_span = std::abs(w.flank_phase(Rm, sign) - w.flank_phase(Ra, sign));
    const int n = std::max(8, static_cast<int>(std::ceil(2 * M_PI * Ra * (w.depth() + s_span) / P / spacing)));
    for (int i = 0; i <= n; ++i) {
      const double rho = Rm + (Ra - Rm) * i / n;
      curve.points.push_back(w.point(rho, w.flank_phase(rho, sign), t.tip_radius - rho));
    }
    curves.push_back(std::move(curve));
  }
  {
    Curve arc{{}, false};
    const int n = std::max(4, static_cast<int>(std::ceil(Ra * M_PI / 4 / spacing)));
    for (int i = 0; i <= n; ++i) arc.points.push_back(w.point(Ra, -P / 16 + P / 8 * i / n, t.tip_radius - Ra));
    curves.push_back(std::move(arc));
  }
  // Rims: the tip face's, the shoulder's, the back face's.
  for (const auto& [radius, z] : {std::pair{t.tip_radius, 0.0}, std::pair{t.shank_radius, -L},
                                  std::pair{t.shank_radius, -t.peg_length}}) {
    Curve rim{{}, true};
    const int n = std::max(16, static_cast<int>(std::ceil(2 * M_PI * radius / spacing)));
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      rim.points.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
    curves.push_back(std::move(rim));
  }
  const auto d = [&t](const Eigen::Vector3d& p) { return threaded_peg_distance(t, p, nullptr); };
  for (const Curve& c : curves) {
    const auto runs = surface_runs(c.points, d);
    for (const auto& run : runs) {
      const int begin = static_cast<int>(out.points_P.size());
      out.points_P.insert(out.points_P.end(), run.begin(), run.end());
      out.chains.push_back({begin, static_cast<int>(out.points_P.size()),
                            c.closed && runs.size() == 1 && run.size() == c.points.size()});
    }
  }
  return out;
}

}  // namespace armmon::sim::contact
