// SPDX-License-Identifier: Apache-2.0
// Whitney's set-up in a bare Bullet world: a rigid round peg held by a six-axis spring (a remote compliance centre
// on its axis) from a support that moves down the hole's axis at a constant, slow speed, against the block with its
// chamfered hole, under either contact backend (docs/fidelity.md). No arm, no controller, no sensor, no gravity
// (Whitney's analysis is quasi-static and weightless): the contact model alone, loaded the way the theory loads it.
// SI units. Frame K is the block's (sim/collision_geometry.h): origin on the hole's axis in the top face, +z up.
#pragma once

#include <cstdint>

#include "sim/cell.h"
#include "sim/types.h"

namespace armmon::sim::fidelity {

struct RigSettings {
  double peg_diameter = 0.025;       ///< m (d)
  double peg_length = 0.080;         ///< m
  double peg_tip_chamfer = 0.0015;   ///< m, 45°, horizontal width
  double clearance = 0.25e-3;        ///< m, radial: the hole's diameter D = d + 2 clearance
  double hole_depth = 0.025;         ///< m
  double hole_chamfer = 0.002;       ///< m, 45°, horizontal width
  double friction = 0.3;             ///< Coulomb μ between peg and block (the pair's: Bullet multiplies the bodies')
  ContactBackend contact = ContactBackend::exact;
  double physics_step = 0.25e-3;     ///< s
  double margin = 1.0e-5;            ///< m, Bullet's collision margin (at most a tenth of the clearance)
  double peg_mass = 1.5;             ///< kg (the cell's payload: gripper and peg)
  /// m, the compliance centre's distance above the tip face's centre, along the peg's axis (Whitney's L_g).
  double compliance_centre = 0;
  /// The support's stiffness at the compliance centre, in the peg's rest axes: N/m across, across, along the axis;
  /// N·m/rad about the two transverse axes and the axis.
  Vector6 stiffness = (Vector6() << 2.0e3, 2.0e3, 2.0e4, 0.5, 0.5, 0.5).finished();
  double damping_ratio = 0.7;        ///< of critical, per axis
  double speed = 0.010;              ///< m/s: the support moves down the hole's axis
  double max_force = 30;             ///< N: the run ends once the support pushes this hard along the axis ...
  double max_time = 6;               ///< s: ... or after this long
  /// Bullet's split impulse (the cell's setting): penetration corrected in position, so no contact stores an
  /// elastic force. Off, the Baumgarte term turns penetration into velocity: the contact acts as a stiff spring.
  bool split_impulse = true;
  /// m: the run ends as inserted once the tip is this deep; 0: within 0.5 mm of the bottom.
  double stop_depth = 0;
  /// m: ... or once the tip is this far past where two-point contact began; 0: not.
  double stop_past_two_point = 0;
  /// Force control instead of the support (the jamming sweep): a constant wrench at the axis point level with the
  /// tip's chamfer foot, in K's
  /// x-z plane, for wrench_time; the run then ends as inserted (the tip went 0.5 mm deeper: it slid in), stuck
  /// (jammed: less, both sides still touching; RigResult's depths show any creep) or left (it turned or backed out of
  /// two-point contact).
  bool wrench_mode = false;
  double wrench_fx = 0;  ///< N along K's x
  double wrench_fz = 0;  ///< N into the hole (down K's z)
  double wrench_m = 0;   ///< N·m about K's y at the tip: positive turns the tip-leading-to-+x peg upright
  double wrench_time = 0.05;  ///< s
};

/// Where the support holds the peg at the start: the tip face's centre at (lateral, 0, height) in K, the peg's axis
/// tilted by `tilt` about K's y, so that going down the axis moves towards +x (the tip leads to +x).
struct RigStart {
  double lateral = 0;   ///< m, along K's x
  double tilt = 0;      ///< rad
  double height = 1e-3; ///< m, of the tip face's centre above the top face
};

enum class RigOutcome {
  inserted,  ///< the tip reached stop_depth (by default within 0.5 mm of the bottom) or went stop_past_two_point on
  stuck,     ///< the support reached max_force first
  timeout,   ///< neither within max_time
  left,      ///< force control: it left two-point contact without sliding in
};
const char* to_string(RigOutcome outcome);

/// What a run measured (m, rad, N). Depths are of the tip face's centre below the top face.
struct RigResult {
  RigOutcome outcome = RigOutcome::timeout;
  double final_depth = 0;
  double max_depth = 0;
  double final_tilt = 0;         ///< rad, the peg's axis against the hole's
  double final_force = 0;        ///< N, the support's push along the axis at the end
  double peak_force = 0;         ///< N, its largest
  double deepest_penetration = 0;
  double time = 0;               ///< s simulated
  double start_depth = 0;        ///< of the tip, after the first step
  std::int64_t steps = 0;
  // The one-point / two-point transition: the first step, held for 20 steps, with lateral contacts (normal within
  // 60° of horizontal) on both sides of the hole's axis (x > 0 and x < 0 in K).
  bool two_point = false;
  double two_point_depth = 0;     ///< of the tip
  double two_point_tilt = 0;      ///< rad
  double two_point_separation = 0;  ///< m along the peg's axis between the two sides' deepest contact points
  double two_point_force = 0;     ///< N, the support's push then
};

/// Runs one descent. Throws ShapeError / std::invalid_argument for a geometry the shapes refuse.
RigResult run_descent(const RigSettings& settings, const RigStart& start);

}  // namespace armmon::sim::fidelity
