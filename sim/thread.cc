// SPDX-License-Identifier: Apache-2.0
#include "sim/thread.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>

#include "sim/bayonet.h"  // kGripperJawLength
#include "sim/spec_pairs.h"

namespace armmon::sim {
namespace {

std::string mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g mm", metres * 1e3);
  return text;
}

void fail(const std::string& what) { throw ShapeError("thread: " + what); }

double number(const std::string& key, const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(v)) fail(key + ": expected a number, got '" + value + "'");
  return v;
}

}  // namespace

ThreadGeometry thread_geometry(const ThreadSpec& s, const ThreadFit& fit) {
  if (!fit.peg->is_circle()) fail("the peg must be round (--peg round or (circle D))");
  const double R = 0.5 * fit.peg->min_width(), Ra = 0.5 * s.major_diameter, P = s.pitch, c = fit.clearance;
  if (!(P > 0)) fail("pitch must be positive");
  if (!(s.major_diameter > 0)) fail("major diameter must be positive");
  if (!(Ra <= R)) fail("a " + mm(s.major_diameter) + " thread is wider than the " + mm(2 * R) + " peg it is cut on");
  if (!(Ra + c < R))
    fail("a " + mm(s.major_diameter) + " thread in a hole " + mm(c) + " wider leaves no shoulder on the " + mm(2 * R) +
         " peg to seat (at most " + mm(2 * (R - c)) + ")");
  contact::ThreadProfile peg_wave;
  peg_wave.pitch = P;
  peg_wave.major_radius = Ra;
  const double h = peg_wave.depth();
  if (!(h <= 0.5 * Ra))
    fail("pitch " + mm(P) + " is larger than a " + mm(s.major_diameter) + " thread can carry: its profile, " + mm(h) +
         " deep, leaves less than half its radius as core (at most " + mm(0.5 * Ra / (h / P)) + ")");
  if (!(c < 0.5 * h))
    fail("the " + mm(c) + " clearance is half the " + mm(h) + " deep thread or more: the flanks would not hold (pitch at least " +
         mm(2 * c / (h / P)) + ")");
  if (!(s.length >= h + P))
    fail(mm(s.length) + " of thread is less than one turn past the tip's cone (at least " + mm(h + P) + ")");
  if (!(s.length <= fit.peg_length - kGripperJawLength))
    fail(mm(s.length) + " of thread reaches into the gripper's jaws (they hold the top " + mm(kGripperJawLength) +
         " of the " + mm(fit.peg_length) + " peg)");
  if (!(s.countersink > 0)) fail("countersink must be positive");
  if (!(Ra + c + s.countersink < fit.block_half_width)) fail("the countersink leaves the block");
  // The shoulder's rim seats on the top face, or on the countersink's cone where that is wider than the shank.
  const double seat = std::max(0.0, Ra + c + s.countersink - R);
  const double seated = s.length + seat;
  if (!(seated <= fit.hole_depth - 1e-3))
    fail("seated, the tip would stand " + mm(seated) + " deep, on the hole's bottom (" + mm(fit.hole_depth) +
         "; at most 1 mm less)");
  if (!(fit.hole_depth > h + s.countersink)) fail("the hole is too shallow for its countersink and thread");
  ThreadGeometry g;
  g.peg.wave = peg_wave;
  g.peg.length = s.length;
  g.peg.tip_radius = peg_wave.minor_radius();
  g.peg.shank_radius = R;
  g.peg.peg_length = fit.peg_length;
  g.hole_wave = peg_wave;
  g.hole_wave.major_radius = Ra + c;
  g.countersink = s.countersink;
  g.seated_depth = seated;
  return g;
}

std::string describe_thread(const ThreadSpec& s) {
  char text[160];
  std::snprintf(text, sizeof text, "pitch=%g,major=%g,length=%g,countersink=%g", s.pitch * 1e3, s.major_diameter * 1e3,
                s.length * 1e3, s.countersink * 1e3);
  return text;
}

ThreadSpec parse_thread(const std::string& text) {
  ThreadSpec s;
  if (text.empty() || text == "default") return s;
  if (text[0] == 'M' || text[0] == 'm') {
    const std::size_t x = text.find_first_of("xX");
    if (x == std::string::npos) fail("expected MDxP (e.g. M24x3), got '" + text + "'");
    s.major_diameter = number("major", text.substr(1, x - 1)) * 1e-3;
    s.pitch = number("pitch", text.substr(x + 1)) * 1e-3;
    return s;
  }
  for (const auto& [key, value] : read_spec_pairs("thread", text, {"pitch", "major", "length", "countersink"},
                                                 "key=value or MDxP")) {
    const double v = value * 1e-3;
    if (key == "pitch") {
      s.pitch = v;
    } else if (key == "major") {
      s.major_diameter = v;
    } else if (key == "length") {
      s.length = v;
    } else {
      s.countersink = v;
    }
  }
  return s;
}

}  // namespace armmon::sim
