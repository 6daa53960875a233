// SPDX-License-Identifier: Apache-2.0
// Whitney's quasi-static conditions against the contact model (docs/fidelity.md): the quick subset of each sweep
// (armmon fidelity --quick), with both contact backends, on the real rig (a bare Bullet world, real contacts). The
// points lie far from the theory's boundaries, where the theory's answer is not in doubt; the full sweeps are the
// command's (tools/fidelity.py), and the committed records are checked to reproduce (fidelity/quick-points-reproduce).
#include <catch2/catch.hpp>

#include <cmath>

#include "sim/fidelity/compliant_peg.h"
#include "sim/fidelity/sweeps.h"
#include "sim/fidelity/whitney.h"

using namespace armmon::sim;
using namespace armmon::sim::fidelity;

TEST_CASE("fidelity: Whitney's formulas", "[quick]") {
  const double d = 0.025, D = 0.0255;
  CHECK(clearance_ratio(d, D) == Approx(0.5 / 25.5));
  CHECK(chamfer_crossing_bound(0.25e-3, 2e-3, 1.5e-3) == Approx(3.75e-3));
  // Small tilts: l ≈ c D / θ; the tip's depth is l + w_p + w to first order.
  CHECK(two_point_separation(d, D, 1e-3) == Approx(0.5e-3 / 1e-3).epsilon(1e-3));
  CHECK(two_point_tip_depth(d, D, 2e-3, 1.5e-3, 1e-3) == Approx(0.5 + 1.5e-3 + 2e-3).epsilon(1e-3));
  // The wedging bound: l(θ_w) = μ d, and θ_w ≈ c D / (μ d) (Whitney's c / μ) when that is small.
  for (const double mu : {0.3, 0.5}) {
    const double theta = wedging_tilt(d, D, mu);
    CHECK(two_point_separation(d, D, theta) == Approx(mu * d).epsilon(1e-9));
    CHECK(theta == Approx(clearance_ratio(d, D) * D / (mu * d)).epsilon(0.15));
    CHECK(may_wedge(two_point_separation(d, D, 1.01 * theta), d, mu));
    CHECK_FALSE(may_wedge(two_point_separation(d, D, 0.99 * theta), d, mu));
  }
}

TEST_CASE("fidelity: the chamfer is crossed well inside its bound and not well outside it, both backends", "[quick]") {
  for (const ContactBackend backend : {ContactBackend::hull, ContactBackend::exact}) {
    for (SweepPoint p : sweep_points(Sweep::chamfer, true)) {
      p.rig.contact = backend;
      const RigResult r = run_descent(p.rig, p.start);
      INFO(to_string(backend) << " " << p.series << " lateral error " << p.start.lateral * 1e3 << " mm = " << p.ratio
                              << " of the bound; " << to_string(r.outcome) << ", depth " << r.max_depth * 1e3 << " mm");
      CHECK(observed(p, r) == p.predicted);
      if (!p.predicted) CHECK(r.max_depth < 0.1e-3);  // the tip face stays on the top face
    }
  }
}

TEST_CASE("fidelity: two-point contact begins at the theory's depth for the tilt it has, both backends", "[quick]") {
  for (const ContactBackend backend : {ContactBackend::hull, ContactBackend::exact}) {
    for (SweepPoint p : sweep_points(Sweep::two_point, true)) {
      p.rig.contact = backend;
      const RigResult r = run_descent(p.rig, p.start);
      const double d = p.rig.peg_diameter, D = d + 2 * p.rig.clearance;
      INFO(to_string(backend) << " " << p.series << " tilt " << p.start.tilt << " rad: two-point at "
                              << r.two_point_depth * 1e3 << " mm, tilt " << r.two_point_tilt << " rad");
      REQUIRE(r.two_point);
      CHECK(r.outcome == RigOutcome::inserted);
      // The compliance centre at the tip keeps the tilt (within the wall friction's moment).
      CHECK(r.two_point_tilt == Approx(p.start.tilt).epsilon(0.05));
      // Geometry at the tilt it has. l = (D − d cos θ) / sin θ magnifies any radial error by 1 / sin θ: a
      // penetration δ at each of the two contacts widens D by 2 δ, so the bound is that plus 50 µm (exact: ~1 µm
      // deep, within a few µm; hull: ~20 µm deep, late by a few tenths of a millimetre).
      const double allowed = 2 * r.deepest_penetration / std::sin(r.two_point_tilt) + 50e-6;
      CHECK(r.two_point_separation == Approx(two_point_separation(d, D, r.two_point_tilt)).margin(allowed));
      CHECK(r.two_point_depth ==
            Approx(two_point_tip_depth(d, D, p.rig.hole_chamfer, p.rig.peg_tip_chamfer, r.two_point_tilt)).margin(allowed));
    }
  }
}

// Wedging needs a squeeze between the two contacts that something must store: in Whitney's analysis the parts'
// elasticity. A rigid contact model (either backend: contacts only push as hard as the motion needs) never builds
// one, so a peg in the wedging region slides in at a few newtons. The test pins both halves: the theory's
// no-wedge point inserts, and the wedging-possible point goes in too (docs/fidelity.md, where they differ).
TEST_CASE("fidelity: no wedging below the bound, and a rigid contact never wedges above it, both backends", "[quick]") {
  for (const ContactBackend backend : {ContactBackend::hull, ContactBackend::exact}) {
    for (SweepPoint p : sweep_points(Sweep::wedge, true)) {
      p.rig.contact = backend;
      const RigResult r = run_descent(p.rig, p.start);
      INFO(to_string(backend) << " " << p.series << " tilt " << p.start.tilt << " rad = " << p.ratio
                              << " of the wedging bound: " << to_string(r.outcome) << ", peak push " << r.peak_force
                              << " N, two-point separation " << r.two_point_separation * 1e3 << " mm");
      CHECK(r.outcome == RigOutcome::inserted);
      if (p.predicted) {
        REQUIRE(r.two_point);
        CHECK(may_wedge(r.two_point_separation, p.rig.peg_diameter, p.rig.friction));  // in the wedging region
        CHECK(r.peak_force < 0.5 * p.rig.max_force);
      }
    }
  }
}

TEST_CASE("fidelity: in two-point contact a wrench below the jamming boundary jams, one above slides in, both backends",
          "[quick]") {
  for (const ContactBackend backend : {ContactBackend::hull, ContactBackend::exact}) {
    for (SweepPoint p : sweep_points(Sweep::jam, true)) {
      p.rig.contact = backend;
      const RigResult r = run_descent(p.rig, p.start);
      INFO(to_string(backend) << " F_x/F_z " << p.fx_over_fz << ", M/(r F_z) " << p.m_over_rfz << " against the boundary "
                              << p.bound << ": " << to_string(r.outcome) << ", moved "
                              << (r.final_depth - r.start_depth) * 1e3 << " mm");
      CHECK(r.outcome == (p.predicted ? RigOutcome::stuck : RigOutcome::inserted));
    }
  }
}
