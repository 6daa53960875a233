// SPDX-License-Identifier: Apache-2.0
#include "sim/fidelity/sweeps.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/fidelity/whitney.h"

namespace armmon::sim::fidelity {
namespace {

// The rest position is this far beyond where the tip's chamfer foot meets the wall (two-point, wedge sweeps), so
// the lateral spring keeps the tip on that wall (0.2 N at 2000 N/m) and the peg's first contact is there.
constexpr double kPreload = 0.1e-3;  // m

std::string series_name(double clearance, double chamfer, double friction) {
  char text[64];
  std::snprintf(text, sizeof text, "d%.2f-w%g-mu%g", clearance * 1e3, chamfer * 1e3, friction);
  return text;
}

// The chamfer sweep: an upright peg, its support's lateral rest at ε along +x; soft laterally (500 N/m) so that
// sliding down the 45° chamfer across ε* needs only a few N; stiff in rotation (500 N·m/rad), as Whitney's crossing
// condition assumes the peg upright (on 0.5 N·m/rad a tip face resting on the rim past ε* tipped the peg over the
// rim into the hole: a moment of 0.3 N·m about the tip); a crossing counts once the tip is 1 mm past the chamfer.
void chamfer_series(double clearance, double chamfer, double friction, std::vector<SweepPoint>* out) {
  const double ratios[] = {0.0, 0.5, 0.8, 0.9, 0.95, 0.98, 1.02, 1.05, 1.1, 1.3, 1.6, 2.0, 3.0};
  for (const double ratio : ratios) {
    SweepPoint p;
    p.sweep = Sweep::chamfer;
    p.rig.clearance = clearance;
    p.rig.hole_chamfer = chamfer;
    p.rig.friction = friction;
    p.rig.stiffness[0] = p.rig.stiffness[1] = 500;
    p.rig.stiffness[3] = p.rig.stiffness[4] = 500;
    p.rig.stop_depth = chamfer + 1e-3;
    p.rig.margin = std::min(1e-5, clearance / 10);
    p.series = series_name(clearance, chamfer, friction);
    p.bound = chamfer_crossing_bound(clearance, chamfer, p.rig.peg_tip_chamfer);
    p.ratio = ratio;
    p.start.lateral = ratio * p.bound;
    p.predicted = ratio < 1;
    p.quick = (ratio == 0.5 || ratio == 1.3) && friction == 0.3 && chamfer == 0.002 && clearance == 0.25e-3;
    out->push_back(p);
  }
}

// A tilted peg on a compliance centre at its tip (Whitney's RCC: a force at the tip turns it not), its tip's chamfer
// foot held on the +x wall: it keeps its tilt down the wall until the peg's -x side meets the hole's lower chamfer
// rim.
SweepPoint tilted(Sweep sweep, double clearance, double friction, double tilt) {
  SweepPoint p;
  p.sweep = sweep;
  p.rig.clearance = clearance;
  p.rig.friction = friction;
  p.rig.margin = std::min(1e-5, clearance / 10);
  p.rig.compliance_centre = 0;
  p.rig.max_force = 30;
  p.series = series_name(clearance, p.rig.hole_chamfer, friction);
  const double d = p.rig.peg_diameter, D = d + 2 * clearance, r = d / 2;
  p.start.tilt = tilt;
  p.start.lateral = D / 2 - r * std::cos(tilt) + p.rig.peg_tip_chamfer * std::sin(tilt) + kPreload;
  p.start.height = 1e-3 + r * std::sin(tilt);
  p.separation = two_point_separation(d, D, tilt);
  const double depth = two_point_tip_depth(d, D, p.rig.hole_chamfer, p.rig.peg_tip_chamfer, tilt);
  const bool before_bottom = depth < p.rig.hole_depth - 0.5e-3;
  // A run ends a few millimetres past the transition it saw (two-point: 2 mm; wedge: 5 mm, far past where a wedge
  // would hold it), or at the bottom.
  p.rig.stop_past_two_point = sweep == Sweep::two_point ? 2e-3 : 5e-3;
  if (sweep == Sweep::two_point) {
    p.bound = depth;
    p.predicted = before_bottom;
  } else {
    p.bound = wedging_tilt(d, D, friction);
    p.ratio = tilt / p.bound;
    p.predicted = before_bottom && may_wedge(p.separation, d, friction);
  }
  return p;
}

// The jamming sweep: the peg placed in two-point contact at tilt θ (the tip's chamfer foot on the +x wall, its -x
// side on the lower chamfer rim), then pushed with F_z = 5 N and a grid of F_x / F_z and M / (r F_z) for 50 ms.
void jam_points(std::vector<SweepPoint>* out) {
  const double clearance = 0.25e-3, friction = 0.3, tilt = 0.05, push = 5;
  for (const double x : {-1.0, 0.0, 1.0, 2.5, 4.0}) {
    for (const double m : {-3.0, -2.0, -1.0, 0.0, 1.5}) {
      SweepPoint p;
      p.sweep = Sweep::jam;
      p.rig.clearance = clearance;
      p.rig.friction = friction;
      p.rig.margin = std::min(1e-5, clearance / 10);
      p.rig.wrench_mode = true;
      p.series = series_name(clearance, p.rig.hole_chamfer, friction);
      const double d = p.rig.peg_diameter, D = d + 2 * clearance, r = d / 2;
      p.start.tilt = tilt;
      p.start.lateral = D / 2 - r * std::cos(tilt) + p.rig.peg_tip_chamfer * std::sin(tilt);
      p.start.height = -two_point_tip_depth(d, D, p.rig.hole_chamfer, p.rig.peg_tip_chamfer, tilt);
      p.rig.wrench_fz = push;
      p.rig.wrench_fx = x * push;
      p.rig.wrench_m = m * r * push;
      p.fx_over_fz = x;
      p.m_over_rfz = m;
      p.separation = two_point_separation(d, D, tilt);
      p.bound = jam_boundary(x, p.separation, d, friction);
      p.ratio = m - p.bound;  // below zero: jams
      p.predicted = m < p.bound;
      p.quick = (x == 0 && (m == -3 || m == 0));
      out->push_back(p);
    }
  }
}

}  // namespace

const char* to_string(Sweep sweep) {
  switch (sweep) {
    case Sweep::chamfer: return "chamfer";
    case Sweep::two_point: return "two-point";
    case Sweep::wedge: return "wedge";
    case Sweep::jam: return "jam";
  }
  return "?";
}

bool parse_sweep(const std::string& name, Sweep* sweep) {
  for (const Sweep s : {Sweep::chamfer, Sweep::two_point, Sweep::wedge, Sweep::jam}) {
    if (name == to_string(s)) {
      *sweep = s;
      return true;
    }
  }
  return false;
}

std::vector<SweepPoint> sweep_points(Sweep sweep, bool quick_only) {
  std::vector<SweepPoint> points;
  if (sweep == Sweep::chamfer) {
    chamfer_series(0.25e-3, 0.002, 0.3, &points);
    chamfer_series(0.25e-3, 0.002, 0.6, &points);
    chamfer_series(0.25e-3, 0.001, 0.3, &points);
    chamfer_series(0.10e-3, 0.002, 0.3, &points);
  } else if (sweep == Sweep::two_point) {
    // Low friction (μ d = 2.5 mm: no wedging) and tilts whose two-point depth spans the hole.
    for (const double tilt : {0.03, 0.04, 0.05, 0.07, 0.10, 0.14}) {
      points.push_back(tilted(sweep, 0.25e-3, 0.1, tilt));
      points.back().quick = tilt == 0.05;
    }
    for (const double tilt : {0.012, 0.016, 0.02, 0.03, 0.045, 0.07}) points.push_back(tilted(sweep, 0.10e-3, 0.1, tilt));
  } else if (sweep == Sweep::jam) {
    jam_points(&points);
  } else {
    // Two clearance ratios, two frictions each, the tilt across the wedging bound θ_w (kept below acos(d / D),
    // where the two-point separation is least).
    const double series[][2] = {{0.25e-3, 0.3}, {0.25e-3, 0.5}, {0.10e-3, 0.2}, {0.10e-3, 0.4}};
    for (const auto& s : series) {
      const double d = 0.025, D = d + 2 * s[0];
      const double theta_w = wedging_tilt(d, D, s[1]);
      for (const double ratio : {0.5, 0.75, 0.9, 1.1, 1.3, 1.7}) {
        const double tilt = std::min(ratio * theta_w, 0.95 * std::acos(d / D));
        points.push_back(tilted(sweep, s[0], s[1], tilt));
        points.back().quick = s[0] == 0.25e-3 && s[1] == 0.5 && (ratio == 0.5 || ratio == 1.7);
      }
    }
  }
  if (quick_only) points.erase(std::remove_if(points.begin(), points.end(), [](const SweepPoint& p) { return !p.quick; }),
                               points.end());
  return points;
}

bool observed(const SweepPoint& point, const RigResult& result) {
  switch (point.sweep) {
    case Sweep::chamfer: return result.outcome == RigOutcome::inserted;
    case Sweep::two_point: return result.two_point;
    case Sweep::wedge: return result.outcome == RigOutcome::stuck && result.two_point;
    case Sweep::jam: return result.outcome == RigOutcome::stuck;
  }
  return false;
}

}  // namespace armmon::sim::fidelity
