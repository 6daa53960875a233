// SPDX-License-Identifier: Apache-2.0
// A threaded hole (a nut's internal thread, thread_profile.h) and its signed distance, on the hole-distance
// interface. SI units (m, rad), block frame K (origin on the hole's axis in the top face, +z up).
//
// The void is the union of three pieces: the thread's bore {r < W(s), z > -depth} (W the basic profile's wave,
// its crest at the internal thread's major radius grown by the fit's clearance), a 45° countersink
// {r < major + countersink + z}, and the free space above the top face {z > 0}. The material's signed distance
// (positive in the void) is the largest of the pieces' inside distances, the bore's the smaller of its wave's and
// its bottom's. At a point in the material it is exact wherever the pieces' own distances are: the countersink's
// and the top face's (half-spaces in the axial plane) always, the thread's as thread_profile.h says (exact on the
// surface, first order off it: 0.1 % of the depth at M24x3); within a pitch of the bottom's edge the bore's
// distance (an intersection's, from outside) is a lower bound. 1-Lipschitz within the thread's 1 + k^2 / 2.
#pragma once

#include <vector>

#include "sim/contact/hole_distance.h"
#include "sim/contact/thread_profile.h"

namespace armmon::sim::contact {

class ThreadedHole final : public HoleDistance {
 public:
  /// void_wave: the internal thread's wave as cut (its major radius includes the clearance). Throws ShapeError
  /// ("thread.hole: ...") for a depth or countersink out of range or a block that does not hold the countersink.
  ThreadedHole(const ThreadProfile& void_wave, double depth, double countersink, double block_half_width,
               double block_height);

  double distance(const Vec3& p_K, Vec3* normal_K) const override;
  /// The crest's two helical edges (at the minor radius) down the bore, the countersink's curves across the flanks
  /// and the crest where it cuts the thread's start, its top rim, and its lower rim where it meets the root flat:
  /// each sampled as a whole curve, then cut to the runs that lie on the material's surface.
  std::vector<EdgeChain> convex_edges(double spacing, double straight_spacing) const override;
  void bounds(Vec3* lo_K, Vec3* hi_K) const override;

  const ThreadProfile& wave() const { return wave_; }
  double depth() const { return depth_; }
  double countersink() const { return countersink_; }

 private:
  ThreadProfile wave_;
  double depth_, countersink_, half_width_, height_;
};

/// Cuts a sampled curve to its runs whose points satisfy |distance| <= 1 nm (on the surface): the helper both
/// threaded sides use to keep only the true edges of a candidate curve.
template <class Distance>
std::vector<std::vector<Vec3>> surface_runs(const std::vector<Vec3>& curve, const Distance& distance) {
  std::vector<std::vector<Vec3>> runs(1);
  for (const Vec3& p : curve) {
    if (std::abs(distance(p)) <= 1e-9) {
      runs.back().push_back(p);
    } else if (!runs.back().empty()) {
      runs.emplace_back();
    }
  }
  if (runs.back().empty()) runs.pop_back();
  return runs;
}

}  // namespace armmon::sim::contact
