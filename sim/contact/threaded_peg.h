// SPDX-License-Identifier: Apache-2.0
// A threaded peg (a bolt's external thread, thread_profile.h): its signed distance and the points the contact
// engine samples on it. SI units (m, rad), the peg's frame P (tip face at z = 0, +z out of the tip).
//
// The peg is the union of its threaded end T and its shank S. T = {-length <= z <= 0, r < W(s)} cut by a 45° tip
// cone {r < tip_radius - z} (tip_radius: the tip face's radius, at most the thread's minor radius, so the thread
// starts on the cone); S = the plain round peg {r <= shank_radius} over z in [-peg_length, -length], whose flat
// underside beyond the thread is the shoulder that seats on the hole. The union's distance is the smaller of the
// two; each part's is the largest of its pieces' (exact inside, a lower bound outside near the parts' own edges);
// the thread's as thread_profile.h says.
#pragma once

#include <Eigen/Core>

#include "sim/contact/peg_samples.h"
#include "sim/contact/thread_profile.h"

namespace armmon::sim::contact {

struct PegThread {
  ThreadProfile wave;        ///< the bolt's thread
  double length = 0;         ///< m: the threaded length from the tip face to the shoulder; 0: a plain peg
  double tip_radius = 0;     ///< m: the tip face's radius (the tip cone starts there)
  double shank_radius = 0;   ///< m: the round peg's radius above the thread
  double peg_length = 0;     ///< m: the whole peg
  bool threaded() const { return length > 0; }
};

/// Signed distance (m) at p_P to the threaded peg, positive outside, and its unit gradient. No allocation.
double threaded_peg_distance(const PegThread& thread, const Eigen::Vector3d& p_P, Eigen::Vector3d* normal_P);

/// The threaded peg's samples, replacing the plain body's: the crest's two helical edges from the shoulder to the
/// tip cone, the cone's curves across the flanks and the crest where it starts the thread, the tip face's rim,
/// the shoulder's rim and the back face's rim; each sampled whole, then cut to its runs on the peg's surface.
PegSamples sample_threaded_peg(const PegThread& thread, double spacing, double straight_spacing);

}  // namespace armmon::sim::contact
