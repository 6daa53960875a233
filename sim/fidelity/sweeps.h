// SPDX-License-Identifier: Apache-2.0
// The fidelity sweeps (docs/fidelity.md): each a grid of descents of the compliant peg rig (compliant_peg.h), every
// point carrying the theory's prediction (whitney.h) beside what it sets up. The command (`armmon fidelity`) runs a
// sweep's points and writes one record each; the tests run the quick subset and check the predictions far from
// the boundary.
#pragma once

#include <string>
#include <vector>

#include "sim/fidelity/compliant_peg.h"

namespace armmon::sim::fidelity {

enum class Sweep {
  chamfer,    ///< an upright peg against its lateral error: crosses the chamfer iff |ε| < Δ + w + w_p
  two_point,  ///< a tilted peg on a compliance centre at its tip: the depth where two-point contact begins
  wedge,      ///< the same at higher friction: wedges iff the two-point separation l <= μ d
  jam,        ///< a constant wrench on a peg placed in two-point contact: jams iff it lies below the jamming boundary
};
const char* to_string(Sweep sweep);
/// "chamfer", "two-point" or "wedge"; false for anything else.
bool parse_sweep(const std::string& name, Sweep* sweep);

struct SweepPoint {
  Sweep sweep = Sweep::chamfer;
  std::string series;  ///< the series it belongs to (fixed clearance, chamfer and friction), e.g. "d0.25-w2-mu0.3"
  RigSettings rig;
  RigStart start;
  double ratio = 0;      ///< the swept value over the theory's bound (ε / ε*, θ / θ_w); 0 for two-point
  // The theory at this point.
  double bound = 0;      ///< chamfer: ε* (m); wedge: θ_w (rad); two-point: the tip's depth at two-point (m)
  double separation = 0; ///< two-point, wedge: l at the start's tilt (m)
  bool predicted = false;  ///< chamfer: crosses; wedge: may wedge (l <= μ d, two-point before the bottom)
  bool quick = false;      ///< in the quick subset (CI): far from the boundary
  double fx_over_fz = 0, m_over_rfz = 0;  ///< jam: the applied wrench, normalised (whitney.h, jam_boundary)
};

/// The sweep's points, in order; with quick_only the quick subset alone.
std::vector<SweepPoint> sweep_points(Sweep sweep, bool quick_only);

/// The outcome the theory is judged on: chamfer: crossed (the tip past the chamfer, `inserted`); wedge: wedged
/// (`stuck` with two-point contact); two-point: two-point contact seen.
bool observed(const SweepPoint& point, const RigResult& result);

}  // namespace armmon::sim::fidelity
