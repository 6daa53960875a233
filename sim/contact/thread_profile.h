// SPDX-License-Identifier: Apache-2.0
// A metric screw thread's surface (ISO 68-1 basic profile, 60° flanks, right-handed, single start) and its signed
// distance. SI units (m, rad), in any right-handed frame whose z is the thread's axis.
//
// In the axial half-plane (r, s), with s = z - pitch (theta - phase) / 2 pi the point's phase along the helix
// (wrapped to [-pitch/2, pitch/2)), the thread's solid is r < W(s): W is the basic profile's trapezoid wave, its
// crest flat at r = major (width pitch/8, centred on s = 0), its root flat at r = major - depth (width pitch/4,
// centred on s = pitch/2), flanks of slope sqrt(3) between (60° included angle), depth = 5H/8, H = sqrt(3)/2 pitch.
// An external thread (a bolt) is that solid; an internal one (a nut) is the void of the same wave, grown radially
// by the fit's clearance.
//
// The 3-D distance: f(r, s) is the exact 2-D distance to the wave in the axial section (segments, closed form);
// as a function of the point, f(r, z - pitch theta / 2 pi) has the gradient f_r e_r + f_s (e_z - k e_theta),
// k = pitch / (2 pi r) the tangent of the helix's lead angle at r, so its norm N = sqrt(f_r^2 + f_s^2 (1 + k^2))
// is at least 1. The thread's distance is f / N with normal grad f / N: the flank's true normal (tilted by the
// lead angle about the radial direction), and its depth to first order. It is exact on the surface (value 0 and
// normal), and off it within O(k^2 d) (the axial section is not perpendicular to a flank that leans by the lead
// angle) and O(d^2 / r) (the helicoid's curvature): at M24x3, k <= 0.046 at the root (r = 10.4 mm; 0.045 for
// the default M20x2.5), so 0.1 % of the depth; a 0.1 mm penetration is off by under 1 um. Lipschitz within
// 1 + k^2 / 2 (0.1 %), not 1.
#pragma once

#include <Eigen/Core>

namespace armmon::sim::contact {

struct ThreadProfile {
  double pitch = 3e-3;        ///< m per turn
  double major_radius = 12e-3;  ///< m: the wave's crest (the bolt's major radius, or the nut's root grown by the fit)
  double phase = 0;           ///< rad: where s = 0 crosses z = 0
  /// m: the basic profile's depth, 5H/8 = 5 sqrt(3) / 16 pitch.
  double depth() const;
  double minor_radius() const { return major_radius - depth(); }
  /// The wave W(s) (m) at phase s (m, any value; periodic).
  double wave(double s) const;
  /// s (m, wrapped to [-pitch/2, pitch/2)) at p.
  double phase_at(const Eigen::Vector3d& p) const;
  /// Signed distance (m) to the surface r = W(s) at p, positive outside the solid r < W(s), with its unit
  /// gradient (out of the solid). See above for where it is exact. No allocation.
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* normal) const;
  /// The point at radius rho on the surface, phase s, height z (theta from s and z).
  Eigen::Vector3d point(double rho, double s, double z) const;
  /// s of the flank through radius rho in [minor, major] (m): the rising flank (s < 0) when sign < 0, else the
  /// falling one (s > 0).
  double flank_phase(double rho, int sign) const;
};

}  // namespace armmon::sim::contact
