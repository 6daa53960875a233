// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/threaded_hole.h"

#include <algorithm>
#include <cmath>

#include "sim/shape.h"

namespace armmon::sim::contact {

ThreadedHole::ThreadedHole(const ThreadProfile& void_wave, double depth, double countersink, double block_half_width,
                           double block_height)
    : wave_(void_wave), depth_(depth), countersink_(countersink), half_width_(block_half_width),
      height_(block_height) {
  if (!(void_wave.pitch > 0 && void_wave.minor_radius() > 0)) throw ShapeError("thread.hole: the wave needs a positive pitch and core");
  if (!(depth > void_wave.depth() + countersink && depth < block_height))
    throw ShapeError("thread.hole: the depth must hold the countersink and a thread and stay inside the block");
  if (!(countersink > 0)) throw ShapeError("thread.hole: the countersink must be positive");
  if (!(void_wave.major_radius + countersink < block_half_width)) throw ShapeError("thread.hole: the countersink leaves the block");
}

double ThreadedHole::distance(const Vec3& p_K, Vec3* normal_K) const {
  const double r = std::hypot(p_K.x(), p_K.y()), z = p_K.z();
  Vec3 n_thread;
  double best = -wave_.distance(p_K, normal_K ? &n_thread : nullptr);  // positive inside the bore's wave
  int piece = 0;
  if (z + depth_ < best) best = z + depth_, piece = 1;  // the bottom
  const double cone = (wave_.major_radius + countersink_ + z - r) / std::sqrt(2.0);
  if (cone > best) best = cone, piece = 2;
  if (z > best) best = z, piece = 3;
  if (normal_K) {
    const double ux = r > 1e-15 ? p_K.x() / r : 1, uy = r > 1e-15 ? p_K.y() / r : 0;
    switch (piece) {
      case 0: *normal_K = -n_thread; break;  // out of the material: into the void, against the wave's own normal
      case 1: *normal_K = Vec3(0, 0, 1); break;
      case 2: *normal_K = Vec3(-ux, -uy, 1) / std::sqrt(2.0); break;
      default: *normal_K = Vec3(0, 0, 1); break;
    }
  }
  return best;
}

std::vector<EdgeChain> ThreadedHole::convex_edges(double spacing, double /*straight_spacing*/) const {
  const ThreadProfile& w = wave_;
  const double P = w.pitch, Ra = w.major_radius, Rm = w.minor_radius(), c = countersink_;
  std::vector<std::vector<Vec3>> curves;
  std::vector<bool> closed;
  // The crest (the nut's minor flat, centred on s = P/2, P/4 wide): its two helical edges down the bore.
  const double lead = P / (2 * M_PI);
  for (double s : {P / 2 - P / 8, P / 2 + P / 8}) {
    std::vector<Vec3> helix;
    const double dz = lead * spacing / std::hypot(Rm, lead);
    const int n = static_cast<int>(std::ceil(depth_ / dz));
    for (int i = 0; i <= n; ++i) helix.push_back(w.point(Rm, s, -depth_ + depth_ * i / n));
    curves.push_back(std::move(helix));
    closed.push_back(false);
  }
  // The countersink's cone r = Ra + c + z across the two flanks: at radius rho it stands at z = rho - Ra - c.
  for (int sign : {-1, 1}) {
    std::vector<Vec3> curve;
    const double s_span = std::abs(w.flank_phase(Rm, sign) - w.flank_phase(Ra, sign));
    const int n = std::max(8, static_cast<int>(std::ceil(2 * M_PI * Ra * (w.depth() + s_span) / P / spacing)));
    for (int i = 0; i <= n; ++i) {
      const double rho = Rm + (Ra - Rm) * i / n;
      // The void's flank: the void's wave is the solid r < W, its crest at s = 0; the nut's ridge is its root.
      curve.push_back(w.point(rho, w.flank_phase(rho, sign), rho - Ra - c));
    }
    curves.push_back(std::move(curve));
    closed.push_back(false);
  }
  // The cone across the crest flat, at z = Rm - Ra - c.
  {
    std::vector<Vec3> arc;
    const int n = std::max(4, static_cast<int>(std::ceil(Rm * M_PI / 2 / spacing)));
    for (int i = 0; i <= n; ++i) arc.push_back(w.point(Rm, P / 2 - P / 8 + P / 4 * i / n, Rm - Ra - c));
    curves.push_back(std::move(arc));
    closed.push_back(false);
  }
  // The countersink's top rim and its lower rim (on the root flat only: elsewhere it is buried in the ridge).
  for (const auto& [radius, z] : {std::pair{Ra + c, 0.0}, std::pair{Ra, -c}}) {
    std::vector<Vec3> rim;
    const int n = std::max(16, static_cast<int>(std::ceil(2 * M_PI * radius / spacing)));
    for (int i = 0; i < n; ++i) {
      const double t = 2 * M_PI * i / n;
      rim.emplace_back(radius * std::cos(t), radius * std::sin(t), z);
    }
    curves.push_back(std::move(rim));
    closed.push_back(z == 0.0);
  }
  std::vector<EdgeChain> out;
  const auto d = [this](const Vec3& p) { return distance(p, nullptr); };
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const auto runs = surface_runs(curves[k], d);
    for (const auto& run : runs) {
      if (run.size() < 1) continue;
      EdgeChain chain;
      chain.points_K = run;
      chain.closed = closed[k] && runs.size() == 1 && run.size() == curves[k].size();
      out.push_back(std::move(chain));
    }
  }
  return out;
}

void ThreadedHole::bounds(Vec3* lo_K, Vec3* hi_K) const {
  *lo_K = Vec3(-half_width_, -half_width_, -height_);
  *hi_K = Vec3(half_width_, half_width_, 0);
}

}  // namespace armmon::sim::contact
