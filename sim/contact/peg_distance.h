// SPDX-License-Identifier: Apache-2.0
// A straight peg's exact signed distance: its outline extruded over z in [-length, 0] of its frame P (tip face at
// z = 0, +z out of the tip), the tip's edge cut by a 45° chamfer (the outline shrunk by z + chamfer above
// z = -chamfer). SI units (m). For a convex section the shrunk outline (an erosion) is the mitered one the hull
// backend builds: the two backends share the peg's geometry exactly. A non-convex peg (exact backend only) keeps
// the erosion: its chamfer is rounded (a cone about the corner) at each re-entrant corner.
//
// Exact inside the peg (the depth of a block's rim in it, with the normal); outside, exact beside its faces and a
// lower bound near its corners and edges (where the nearest outline point is a vertex); 1-Lipschitz everywhere.
#pragma once

#include <Eigen/Core>

#include "sim/contact/outline.h"
#include "sim/contact/peg_pins.h"
#include "sim/contact/threaded_peg.h"

namespace armmon::sim::contact {

class PegDistance {
 public:
  /// section: the peg's section (its frame is P's xy), length > tip_chamfer >= 0 (m).
  PegDistance(const Section& section, double length, double tip_chamfer);
  /// With a bayonet's pins (peg_pins.h; count 0: none). The peg is the union of its body and its pins, whose
  /// distance is the smaller of the two: exact outside the union (in free space, where the block's rims are met),
  /// and inside either part except within a pin's radius of its root, where the part's own surface buried in the
  /// other is nearer than the union's; 1-Lipschitz everywhere.
  PegDistance(const Section& section, double length, double tip_chamfer, const PegPins& pins);
  /// A threaded peg (threaded_peg.h; thread.threaded() false: the plain peg): its distance replaces the body's.
  PegDistance(const Section& section, double length, double tip_chamfer, const PegPins& pins, const PegThread& thread);

  /// Signed distance (m) at p_P, positive outside, and its unit gradient (out of the peg). No allocation.
  double distance(const Eigen::Vector3d& p_P, Eigen::Vector3d* normal_P) const;
  /// The same distance and normal, bit for bit, and for a plain peg (plain()) the outline's 2-D distance at p_P's
  /// xy that it came from (the contact engine's bounds: the peg lies where that distance is <= 0).
  double distance(const Eigen::Vector3d& p_P, Eigen::Vector3d* normal_P, OutlineDistance* outline_P) const;
  /// No pins, no thread: the body alone, its distance the outline's extruded with the profile.
  bool plain() const { return pins_.count == 0 && !thread_.threaded(); }

  const Outline& outline() const { return outline_; }
  double length() const { return length_; }
  double tip_chamfer() const { return chamfer_; }
  const PegPins& pins() const { return pins_; }
  const PegThread& thread() const { return thread_; }

 private:
  Outline outline_;
  double length_, chamfer_;
  PegPins pins_;
  PegThread thread_;
};

}  // namespace armmon::sim::contact
