// SPDX-License-Identifier: Apache-2.0
// A bayonet joint as the cell builds it: a round peg with radial pins, a hole with matching L-slots (docs/contact.md,
// *Bayonets*). The description people give (SI units: m, rad) and the validation that turns it into the two sides'
// geometry, with one clear line for what does not fit.
#pragma once

#include <string>

#include "sim/contact/bayonet_hole.h"
#include "sim/contact/peg_pins.h"
#include "sim/shape.h"

namespace armmon::sim {

/// How far down from its top the gripper's jaws hold the peg (m): pins must stand below them.
inline constexpr double kGripperJawLength = 0.020;

/// The defaults are scaled to the cell's round peg (25 mm, 80 mm long) and hole (0.25 mm clearance, 25 mm deep,
/// 2 mm chamfer): three 3 mm pins standing 4 mm out, 10 mm above the tip; slots 3.5 mm wide, their foot 14 mm
/// down, a 30° turn.
struct BayonetSpec {
  int pins = 3;                  ///< evenly spaced; pin 0 on the peg frame's +x, its slot on the block frame's +x
  double pin_diameter = 3e-3;    ///< m
  double pin_length = 4e-3;      ///< m, out of the peg's side
  double pin_height = 10e-3;     ///< m, the pins' axes above the tip face
  double slot_width = 3.5e-3;    ///< m: the entry's width and the turn's height
  double foot_depth = 14e-3;     ///< m below the top face: the slot's foot (the floor the pins stand on)
  double turn = 30 * M_PI / 180;  ///< rad, the locking turn: clockwise seen from above (positive about the tool's z)
};

/// The two sides' geometry, in the contact engine's terms.
struct BayonetGeometry {
  contact::PegPins pins;       ///< in the peg's frame P
  contact::BayonetSlots slots;  ///< in the block's frame K
};

/// What the cell needs to know to fit a bayonet: the peg, the hole (m).
struct BayonetFit {
  const Section* peg = nullptr;
  double peg_length = 0, tip_chamfer = 0, clearance = 0, hole_depth = 0, hole_chamfer = 0;
};

/// Validates the spec against the peg and hole; throws ShapeError with one line naming what does not fit: no pins
/// (or more than 6), a peg that is not round, a pin of no size or wider than the peg's radius, a slot narrower
/// than (or as wide as) its pin, pins on the tip's chamfer or in the gripper's jaws, pins too short to reach past
/// the hole's chamfer, a turn out of (0, 90°], slots that run into each other, a foot with no material above the
/// turn or one that puts the tip on the hole's bottom.
BayonetGeometry bayonet_geometry(const BayonetSpec& spec, const BayonetFit& fit);

/// The spec as `pins=3,pin=3,length=4,height=10,slot=3.5,foot=14,turn=30` (mm, degrees), as parse_bayonet reads.
std::string describe_bayonet(const BayonetSpec& spec);
/// Reads `key=value,...` (mm, degrees; any subset, the rest default; `default` or empty: all defaults); throws
/// ShapeError for an unknown key or a value that is not a number.
BayonetSpec parse_bayonet(const std::string& text);

}  // namespace armmon::sim
