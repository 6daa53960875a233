// SPDX-License-Identifier: Apache-2.0
// A screw thread as the cell builds it: an ISO metric external thread on the round peg's end, below a shoulder,
// and the matching internal thread in the hole, under a 45° countersink (docs/thread.md, docs/contact.md,
// *Screw threads*). The description people give (SI units: m) and the validation that turns it into the two
// sides' geometry, with one clear line for what does not fit.
#pragma once

#include <string>

#include "sim/contact/thread_profile.h"
#include "sim/contact/threaded_peg.h"
#include "sim/shape.h"

namespace armmon::sim {

/// The defaults: M20x2.5 (ISO 261's coarse pitch for 20 mm) on the cell's 25 mm peg, 5 mm of thread below a
/// 2.5 mm shoulder that seats on the top face beside a 1 mm countersink. Seated about one turn after the thread's
/// start: within one stroke of the PUMA's wrist (docs/thread.md says why).
struct ThreadSpec {
  double pitch = 2.5e-3;         ///< m per turn (right-handed, single start)
  double major_diameter = 20e-3;  ///< m, the peg's thread (the hole's is grown by the cell's clearance)
  double length = 5e-3;          ///< m of thread from the tip face to the shoulder
  double countersink = 1e-3;     ///< m, the hole's 45° countersink (radial and axial)
};

/// The two sides' geometry, in the contact engine's terms, and what a strategy may be told of it (nominal).
struct ThreadGeometry {
  contact::PegThread peg;            ///< in the peg's frame P
  contact::ThreadProfile hole_wave;  ///< in the block's frame K: the void's wave (major radius + clearance)
  double countersink = 0;            ///< m
  double seated_depth = 0;           ///< m: the tip's depth below the top face with the shoulder seated
};

/// What the cell needs to know to fit a thread: the peg, the hole (m).
struct ThreadFit {
  const Section* peg = nullptr;
  double peg_length = 0, clearance = 0, hole_depth = 0, block_half_width = 0;
};

/// Validates the spec against the peg and hole; throws ShapeError with one line naming what does not fit: a peg
/// that is not round, a pitch of no size or larger than the thread can carry (its profile deeper than half the
/// thread's radius), a thread wider than the peg or leaving no shoulder to seat, a clearance that is half the
/// thread's depth or more, a thread shorter than a turn past the tip's cone or reaching into the gripper's jaws, a
/// countersink of no size or beyond the block, a seat that would stand the tip on the hole's bottom.
ThreadGeometry thread_geometry(const ThreadSpec& spec, const ThreadFit& fit);

/// The spec as `pitch=2.5,major=20,length=5,countersink=1` (mm), as parse_thread reads.
std::string describe_thread(const ThreadSpec& spec);
/// Reads `MDxP` (e.g. M20x2.5: the rest default), or `key=value,...` (mm; pitch, major, length, countersink; any
/// subset, the rest default), or `default` / empty; throws ShapeError for an unknown key or a value that is not a
/// number.
ThreadSpec parse_thread(const std::string& text);

}  // namespace armmon::sim
