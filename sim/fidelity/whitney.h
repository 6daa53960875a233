// SPDX-License-Identifier: Apache-2.0
// Whitney's quasi-static peg-in-hole conditions (D. E. Whitney, "Quasi-static assembly of compliantly supported
// rigid parts", ASME J. Dyn. Sys. Meas. Control 104, 1982) for a chamfered round peg in a chamfered round hole,
// in the exact 2-D geometry the derivations in docs/fidelity.md give (Whitney's small-angle forms beside them).
// Symbols: d the peg's diameter, D = d + 2 Δ the hole's (Δ the radial clearance), c = (D − d) / D the clearance
// ratio, w the hole's 45° chamfer width, w_p the peg's, μ the Coulomb coefficient, θ the peg's tilt, l the
// distance along the peg's axis between the two contact points of a two-point contact. SI units (m, rad).
#pragma once

#include <cmath>

namespace armmon::sim::fidelity {

/// c = (D − d) / D.
inline double clearance_ratio(double d, double D) { return (D - d) / D; }

/// Chamfer crossing: an upright peg pushed down with lateral error |ε| lands with its tip face inside the
/// chamfer's top outline, and slides in, iff |ε| < Δ + w + w_p (for μ < 1, the 45° chamfer's slope).
inline double chamfer_crossing_bound(double clearance, double hole_chamfer, double peg_chamfer) {
  return clearance + hole_chamfer + peg_chamfer;
}

/// Two-point contact at tilt θ (the tip's chamfer foot on one wall, the hole's lower chamfer rim on the peg's
/// opposite side): l = (D − d cos θ) / sin θ, ≈ c D / θ for small θ.
inline double two_point_separation(double d, double D, double tilt) {
  return (D - d * std::cos(tilt)) / std::sin(tilt);
}

/// The depth of the tip face's centre below the top face at that moment: (w_p + l) cos θ − (d / 2) sin θ + w.
inline double two_point_tip_depth(double d, double D, double hole_chamfer, double peg_chamfer, double tilt) {
  return (peg_chamfer + two_point_separation(d, D, tilt)) * std::cos(tilt) - 0.5 * d * std::sin(tilt) + hole_chamfer;
}

/// Wedging is possible (both contact forces inside their friction cones along the line joining them, so the peg
/// can be held by an internal squeeze, whatever the applied force) iff l <= μ d. In Whitney's small-angle form
/// l ≈ c D / θ: the peg may wedge iff θ >= c D / (μ d) ≈ c / μ.
inline bool may_wedge(double separation, double d, double friction) { return separation <= friction * d; }

/// The tilt at which the two-point separation equals μ d (the wedging bound on the tilt at two-point contact),
/// by bisection on l(θ), which falls monotonically from θ = 0 to its least, sqrt(D² − d²), at cos θ = d / D.
inline double wedging_tilt(double d, double D, double friction) {
  double lo = 1e-9, hi = std::acos(d / D);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (two_point_separation(d, D, mid) > friction * d ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Jamming in two-point contact (small angles; docs/fidelity.md): with the applied wrench at the axis point level with
/// the tip's chamfer foot, normalised as x = F_x / F_z and m = M / (r F_z) (M positive turning the peg upright), a
/// static balance exists (the peg jams) iff m < jam_boundary(x): the boundary runs from (−1/μ, −1 − l/(μ r)) to
/// (1/μ, 1), horizontally on to the right of it, and with slope l / r to the left. With l <= μ d every wrench can be
/// held (wedging): +infinity.
inline double jam_boundary(double x, double separation, double d, double friction) {
  if (separation <= friction * d) return HUGE_VAL;
  const double r = d / 2, lr = separation / r;
  const double x1 = 1 / friction, m1 = 1, x3 = -1 / friction, m3 = -1 - lr / friction;
  if (x >= x1) return m1;
  if (x <= x3) return m3 + lr * (x - x3);
  return m3 + (m1 - m3) * (x - x3) / (x1 - x3);
}

}  // namespace armmon::sim::fidelity
