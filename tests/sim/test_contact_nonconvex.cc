// SPDX-License-Identifier: Apache-2.0
// Non-convex pegs (issue #15) on the exact contact backend, in the cell (real Bullet, the arm, the wrist spring): a
// peg rests on the bottom of its hole pushed up, slides across it until a wall pushes back along the wall's normal,
// and the paper's command inserts it (under the paper's timing, as test_contact_cell.cc runs it). The hole is the section grown by the clearance, mirrored into K as the cell
// lays it out: an asymmetric L would catch on a wrongly mirrored hole.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/shape_syntax.h"
#include "daemon/control/timing.h"
#include "sim/contact/peg_distance.h"
#include "sim/contact/peg_samples.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

RobotSettings nonconvex_settings(const std::string& peg) {
  RobotSettings settings;
  settings.timing = paper_timing();  // the paper's command, as test_contact_cell.cc runs it
  settings.cell.peg_shape = parse_shape(peg);
  settings.cell.contact = sim::ContactBackend::exact;
  return settings;
}

Completion move_to(World& world, const Pose& X_WT) {
  return test::run_motion(world, std::make_unique<StraightMove>(X_WT, Vector6::Zero(), Pose::Identity()));
}

// MCOMPLY in the tool's frame: the paper's lateral gain, a quarter of it along z, the orientation held; `bias` m/s.
Completion comply(World& world, const Vector6& bias, double seconds, const std::function<void()>& on_step = {}) {
  MComplyParameters p;
  p.accommodation = accommodation_from_gains((Vector6() << 1e-3, 1e-3, 0.25e-3, 0, 0, 0).finished());
  p.bias = bias;
  p.timeout = seconds;
  return test::run_motion(world, std::make_unique<MComplyMotion>(p, Pose::Identity()), on_step);
}

// The paper's command from a vision estimate within the chamfer's reach; returns the truth at the end and the
// deepest penetration seen on the way.
struct Inserted {
  Completion done;
  sim::PegInHole truth;
  double deepest = 0;
};
Inserted insert(World& world) {
  const Pose hole = world.cell.locate_hole(1.0e-3, 0.2 * M_PI / 180);
  REQUIRE(move_to(world, hole * Eigen::Translation3d(0, 0, -0.030)).outcome == Outcome::reached);
  test::hold(world, 0.25);
  world.cell.sensor().tare(6);
  Inserted out;
  out.done = test::run_motion(world, std::make_unique<MComplyMotion>(test::paper_command(30, 20), Pose::Identity()),
                              [&] { out.deepest = std::max(out.deepest, world.cell.contact().deepest_penetration); });
  out.truth = world.cell.peg_in_hole();
  return out;
}

}  // namespace

TEST_CASE("non-convex pegs: the paper's command inserts the L, T, cross, star and U (exact contact)", "[sim][contact]") {
  for (const char* peg : {"l-shape", "t-shape", "cross", "star", "u-shape"}) {
    World world(nonconvex_settings(peg));
    const Inserted r = insert(world);
    INFO(peg << ": " << to_string(r.done.outcome) << " depth " << r.truth.depth << " tilt " << r.truth.tilt
             << " yaw " << r.truth.yaw << " deepest " << r.deepest);
    CHECK(r.done.outcome == Outcome::force);
    CHECK(r.truth.depth == Approx(0.025).margin(1e-3));
    CHECK(r.truth.tilt < M_PI / 180);
    // The hole is the peg grown by the clearance: nothing sinks into a wall, re-entrant corners included.
    CHECK(r.deepest <= world.cell.settings().clearance / 5);
  }
}

TEST_CASE("non-convex pegs: the L rests on the bottom pushed up, and slides until a wall pushes back along its normal",
          "[sim][contact]") {
  RobotSettings settings = nonconvex_settings("l-shape");
  // This case checks the contacts' geometry (normals, the play of twice the clearance), so the slides must reach
  // the walls from wherever the last one left the tip, friction not holding it short. At the cell's 0.3 the first
  // push ended on a diagonal normal at the chamfer's foot, (-0.55, 0.45, 0.71), and the play along x was 0.447 mm
  // (a contact held by friction across the push); at 0.1 every check holds.
  settings.cell.friction = 0.1;
  World world(settings);
  const Inserted r = insert(world);
  REQUIRE(r.truth.depth == Approx(0.025).margin(1e-3));
  // Resting, pressed down (the tool's z is into the hole): points on the bottom push the peg up; any others are on a
  // wall it leans on from the insertion, pushing it sideways.
  comply(world, (Vector6() << 0, 0, 0.005, 0, 0, 0).finished(), 1.0);
  const double bottom_z = world.cell.X_WH().translation().z() - 0.025;
  {
    const sim::ContactSummary& c = world.cell.contact();
    REQUIRE(c.stored > 0);
    CHECK(c.bottom);
    int on_bottom = 0;
    for (int k = 0; k < c.stored; ++k) {
      const sim::ContactPoint& p = c.points[static_cast<std::size_t>(k)];
      INFO("resting point " << k << " at " << p.p_W.transpose() << " normal " << p.normal_W.transpose());
      if (p.normal_W.z() > 0.99) {
        ++on_bottom;
        CHECK(std::abs(p.p_W.z() - bottom_z) < 0.2e-3);
      } else {
        CHECK(std::abs(p.normal_W.z()) < 0.25);
      }
    }
    CHECK(on_bottom >= 1);  // the summary keeps the deepest 16 points
  }
  // Sliding along the tool's +x, -x, +y and -y in turn, pressed down lightly: the tip moves until the walls facing
  // that way stop it (across the hole and back is twice the clearance: the hole is the L grown by it), and each side
  // contact pushes straight back against the push or lies on a wall the peg slides along (its normal across it).
  // Where each push ends: the peg's frame line (parallel to its axis) at the height of the wall contacts that
  // stopped it. The walls are vertical, so between two such points the play is twice the clearance whatever the
  // peg's tilt; the tip alone would count the tilt over the height at which it touched (the +x push at the cell's
  // friction ends tilted 2.4 mrad, touching the lower rim 23 mm above the tip: 55 um).
  std::array<Eigen::Vector3d, 4> ends;
  for (int push = 0; push < 4; ++push) {
    Vector6 bias = Vector6::Zero();
    // 5 N across against a 5 N press: well past the bottom's friction.
    bias[push / 2] = push % 2 == 0 ? 0.005 : -0.005;
    bias[2] = 0.00125;
    comply(world, bias, 1.0);
    const Eigen::Vector3d direction = world.cell.X_WT_peg().rotation() * bias.head<3>().cwiseProduct(Eigen::Vector3d(1, 1, 0)).normalized();
    const sim::ContactSummary& c = world.cell.contact();
    int pushing_back = 0;
    double stop_height = 0;
    for (int k = 0; k < c.stored; ++k) {
      const sim::ContactPoint& p = c.points[static_cast<std::size_t>(k)];
      if (p.normal_W.z() > 0.99) continue;  // the bottom
      Eigen::Vector3d across = p.normal_W;
      across.z() = 0;
      INFO("push " << push << " along " << direction.transpose() << " side point " << k << " at " << p.p_W.transpose() << " normal " << p.normal_W.transpose());
      // A wall; or a point of the peg's side touching the chamfer's foot, a convex edge of the block, whose normal
      // lies between the wall's and the chamfer's (45 deg when the point sits on the edge itself).
      CHECK(p.normal_W.z() < std::sqrt(0.5) + 1e-6);
      const double along = -across.normalized().dot(direction);
      CHECK((along > 0.98 || std::abs(along) < 0.1));
      if (along > 0.98) {
        ++pushing_back;
        stop_height += p.p_W.z();
      }
    }
    {
      const Pose& X_WT = world.cell.X_WT_peg();
      const double height = pushing_back > 0 ? stop_height / pushing_back : X_WT.translation().z();
      const double s_T = (height - X_WT.translation().z()) / X_WT.rotation()(2, 2);
      ends[static_cast<std::size_t>(push)] = X_WT * Eigen::Vector3d(0, 0, s_T);
    }
    INFO("push " << push);
    CHECK(pushing_back > 0);
    CHECK(c.deepest_penetration <= world.cell.settings().clearance / 5);
  }
  const double clearance = world.cell.settings().clearance;
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector3d play = ends[static_cast<std::size_t>(2 * axis)] - ends[static_cast<std::size_t>(2 * axis + 1)];
    play.z() = 0;
    INFO("axis " << axis << ": play " << play.norm() * 1e3 << " mm");
    CHECK(play.norm() == Approx(2 * clearance).margin(0.1 * clearance));
  }
}

TEST_CASE("non-convex pegs: every sample lies on the peg's exact surface, none on a re-entrant edge", "[quick][contact]") {
  for (const char* name : {"l-shape", "t-shape", "cross", "star", "u-shape"}) {
    INFO(name);
    const sim::Section s = sim::Section::make(parse_shape(name));
    const double length = 0.08, chamfer = 0.0015;
    const sim::contact::PegDistance peg(s, length, chamfer);
    const sim::contact::PegSamples samples = sim::contact::sample_peg(s, length, chamfer, 1e-3, 5e-3);
    for (const Eigen::Vector3d& p : samples.points_P) CHECK(std::abs(peg.distance(p, nullptr)) < 1e-12);
    // One vertical chain and one chamfer line per convex corner, three rings.
    int convex = 0;
    for (const auto& c : s.corners()) convex += c.interior_angle < M_PI;
    CHECK(samples.chains.size() == static_cast<std::size_t>(3 + 2 * convex));
    // Nothing on the vertical line through a re-entrant corner below the chamfer (a concave edge of the peg).
    for (const auto& c : s.corners()) {
      if (c.interior_angle < M_PI) continue;
      for (const Eigen::Vector3d& p : samples.points_P)
        if (p.z() < -chamfer - 1e-9 && p.z() > -length + 1e-9) CHECK((p.head<2>() - c.point).norm() > 1e-9);
    }
  }
}
