// SPDX-License-Identifier: Apache-2.0
#include "sim/bayonet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>

#include "sim/spec_pairs.h"

namespace armmon::sim {
namespace {

std::string mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g mm", metres * 1e3);
  return text;
}

std::string deg(double radians) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g deg", radians * 180 / M_PI);
  return text;
}

void fail(const std::string& what) { throw ShapeError("bayonet: " + what); }

}  // namespace

BayonetGeometry bayonet_geometry(const BayonetSpec& s, const BayonetFit& fit) {
  if (s.pins < 1) fail("no pins (a bayonet needs 1 to 6)");
  if (s.pins > 6) fail(std::to_string(s.pins) + " pins: at most 6");
  if (!fit.peg->is_circle()) fail("the peg must be round (--peg round or (circle D))");
  const double R = 0.5 * fit.peg->min_width(), r = 0.5 * s.pin_diameter;
  const double bore = R + fit.clearance;
  if (!(s.pin_diameter > 0)) fail("pin diameter must be positive");
  if (!(s.pin_diameter < R)) fail("a " + mm(s.pin_diameter) + " pin is too thick for a " + mm(2 * R) + " peg (below its radius)");
  if (!(s.pin_length > 0)) fail("pin length must be positive");
  if (!(s.slot_width >= s.pin_diameter))
    fail("the slot (" + mm(s.slot_width) + " wide) is narrower than its pin (" + mm(s.pin_diameter) + ")");
  if (!(s.slot_width > s.pin_diameter))
    fail("the slot is as wide as its pin (" + mm(s.pin_diameter) + "): no clearance");
  if (!(s.pin_height - r >= fit.tip_chamfer))
    fail("pins at " + mm(s.pin_height) + " above the tip stand on its chamfer (at least " + mm(fit.tip_chamfer + r) + ")");
  if (!(s.pin_height + r <= fit.peg_length - kGripperJawLength))
    fail("pins at " + mm(s.pin_height) + " above the tip reach into the gripper's jaws (they hold the top " +
         mm(kGripperJawLength) + " of the " + mm(fit.peg_length) + " peg)");
  if (!(R + s.pin_length > bore + fit.hole_chamfer))
    fail("pins " + mm(s.pin_length) + " long do not reach past the hole's chamfer (longer than " +
         mm(fit.clearance + fit.hole_chamfer) + ")");
  if (!(s.turn > 0 && s.turn <= M_PI / 2)) fail("turn " + deg(s.turn) + " out of range (0, 90 deg]");
  const double h = 0.5 * s.slot_width;
  const double room = 2 * M_PI / s.pins - 2 * std::asin(std::min(1.0, h / bore));
  if (!(s.turn < room))
    fail(std::to_string(s.pins) + " slots with a " + deg(s.turn) + " turn run into each other round the hole (at most " +
         deg(room) + ")");
  if (!(s.foot_depth > s.slot_width + fit.hole_chamfer))
    fail("foot " + mm(s.foot_depth) + " deep leaves no material above the turn (deeper than " +
         mm(s.slot_width + fit.hole_chamfer) + ")");
  // With the pins on the foot, the tip stands this deep (and a millimetre above the bottom at least).
  const double tip = s.foot_depth - r + s.pin_height;
  if (!(tip <= fit.hole_depth - 1e-3))
    fail("with the pins on the foot the tip would stand " + mm(tip) + " deep, on the hole's bottom (" +
         mm(fit.hole_depth) + "; foot + pin height - pin radius at most 1 mm less)");
  BayonetGeometry g;
  g.pins.count = s.pins;
  g.pins.radius = r;
  g.pins.length = s.pin_length;
  g.pins.height = s.pin_height;
  g.pins.phase = 0;
  g.pins.peg_radius = R;
  g.slots.count = s.pins;
  g.slots.width = s.slot_width;
  // The slots' outer wall a clearance beyond the pins' ends when the peg stands off-centre by its own clearance in
  // the bore, and beyond their end rims' corners, which stand out r^2 / (2 reach) past the reach: with only the
  // clearance, a pin of an off-centre peg jammed on the turn's outer wall (seed 8 of the campaigns' world).
  const double reach = R + s.pin_length;
  g.slots.outer_radius = reach + 2 * fit.clearance + r * r / (2 * reach);
  g.slots.foot_depth = s.foot_depth;
  // The aligned peg's P is K turned by pi about x: a pin at angle a in P is at -a in K, a turn about the tool's z
  // (K's -z) is minus one about K's z.
  g.slots.turn = -s.turn;
  g.slots.phase = 0;
  return g;
}

std::string describe_bayonet(const BayonetSpec& s) {
  char text[200];
  std::snprintf(text, sizeof text, "pins=%d,pin=%g,length=%g,height=%g,slot=%g,foot=%g,turn=%g", s.pins,
                s.pin_diameter * 1e3, s.pin_length * 1e3, s.pin_height * 1e3, s.slot_width * 1e3, s.foot_depth * 1e3,
                s.turn * 180 / M_PI);
  return text;
}

BayonetSpec parse_bayonet(const std::string& text) {
  BayonetSpec s;
  if (text.empty() || text == "default") return s;
  for (const auto& [key, v] :
       read_spec_pairs("bayonet", text, {"pins", "pin", "length", "height", "slot", "foot", "turn"})) {
    if (key == "pins") {
      if (v != std::floor(v)) {
        char got[32];
        std::snprintf(got, sizeof got, "%g", v);
        fail(std::string("pins: expected a whole number, got '") + got + "'");
      }
      s.pins = static_cast<int>(std::max(-1.0, std::min(v, 1000.0)));
    } else if (key == "pin") {
      s.pin_diameter = v * 1e-3;
    } else if (key == "length") {
      s.pin_length = v * 1e-3;
    } else if (key == "height") {
      s.pin_height = v * 1e-3;
    } else if (key == "slot") {
      s.slot_width = v * 1e-3;
    } else if (key == "foot") {
      s.foot_depth = v * 1e-3;
    } else {
      s.turn = v * M_PI / 180;
    }
  }
  return s;
}

}  // namespace armmon::sim
