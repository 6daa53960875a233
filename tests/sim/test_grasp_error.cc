// SPDX-License-Identifier: Apache-2.0
// The peg's grasp error (--grasp-error DEG,MM, sim/grasp_error.h): drawn from its own stream within the bounds,
// applied to the peg's body (its true axis tilted by the drawn angle in the cell) but not to the arm's tool frame,
// and with no bound the cell is the one it was, byte for byte.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "sim/cell.h"
#include "sim/grasp_error.h"

using namespace armmon;

namespace {

sim::CellSettings trial_cell(std::uint64_t seed) {
  sim::CellSettings s;
  s.seed = seed;
  s.start = sim::StartPose::home;
  s.block = sim::BlockPlacement::drawn;
  s.perturb = sim::PerturbLevel::nominal;
  return s;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

TEST_CASE("the grasp error's bound reads DEG,MM within its limits, one message per mistake", "[quick][world]") {
  const sim::GraspErrorBound b = sim::parse_grasp_error("2,1");
  CHECK(b.tilt == Approx(2 * M_PI / 180));
  CHECK(b.offset == Approx(1e-3));
  CHECK(b.any());
  CHECK_FALSE(sim::parse_grasp_error("0,0").any());
  CHECK_THROWS_WITH(sim::parse_grasp_error("2"), Catch::Contains("expected DEG,MM"));
  CHECK_THROWS_WITH(sim::parse_grasp_error("two,1"), Catch::Contains("expected DEG,MM"));
  CHECK_THROWS_WITH(sim::parse_grasp_error("2,"), Catch::Contains("expected DEG,MM"));
  CHECK_THROWS_WITH(sim::parse_grasp_error("-1,1"), Catch::Contains("the tilt -1 deg is out of range"));
  CHECK_THROWS_WITH(sim::parse_grasp_error("11,1"), Catch::Contains("the tilt 11 deg is out of range"));
  CHECK_THROWS_WITH(sim::parse_grasp_error("2,6"), Catch::Contains("the offset 6 mm is out of range"));
}

TEST_CASE("the grasp is drawn within its bounds from its own stream: same seed, same grasp", "[quick][world]") {
  const sim::GraspErrorBound bound = sim::parse_grasp_error("2,1");
  bool tilts_differ = false;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const sim::Grasp g = sim::draw_grasp(bound, sim::Rng(seed));
    CHECK(g.tilt >= 0);
    CHECK(g.tilt < bound.tilt);
    CHECK(g.offset_F.norm() < bound.offset + 1e-15);
    CHECK(g.tilt_axis >= 0);
    CHECK(g.tilt_axis < 2 * M_PI);
    const sim::Grasp again = sim::draw_grasp(bound, sim::Rng(seed));
    CHECK(again.tilt == g.tilt);
    CHECK(again.tilt_axis == g.tilt_axis);
    CHECK(again.offset_F == g.offset_F);
    if (seed > 1 && g.tilt != sim::draw_grasp(bound, sim::Rng(seed - 1)).tilt) tilts_differ = true;
  }
  CHECK(tilts_differ);
  // No bound: nothing drawn, the nominal grasp.
  const sim::Grasp none = sim::draw_grasp(sim::GraspErrorBound{}, sim::Rng(7));
  CHECK(none.tilt == 0);
  CHECK(none.offset_F == Eigen::Vector2d::Zero());

  // In the cell: the same seed draws the same grasp, and the grasp's stream moves nothing else.
  sim::CellSettings a = trial_cell(31), b = a;
  b.grasp_error = bound;
  const sim::Cell ca(a), cb(b), cb2(b);
  CHECK(cb.drawn().grasp.tilt == cb2.drawn().grasp.tilt);
  CHECK(cb.drawn().grasp.tilt_axis == cb2.drawn().grasp.tilt_axis);
  CHECK(cb.drawn().grasp.offset_F == cb2.drawn().grasp.offset_F);
  CHECK(cb.drawn().grasp.tilt > 0);
  CHECK(ca.X_WH().isApprox(cb.X_WH(), 0));
  CHECK(ca.drawn().vision.x == cb.drawn().vision.x);
  CHECK(ca.drawn().perturbation.friction == cb.drawn().perturbation.friction);
  CHECK(ca.drawn().sensor_rate_error == cb.drawn().sensor_rate_error);
}

TEST_CASE("the drawn grasp is applied: the peg's true axis is tilted by the drawn angle, the arm's tool frame is not",
          "[quick][world]") {
  sim::CellSettings s = trial_cell(41);
  s.grasp_error = sim::parse_grasp_error("2,1");
  const sim::Cell cell(s);
  const sim::Grasp& g = cell.drawn().grasp;
  REQUIRE(g.tilt > 0.2 * M_PI / 180);  // this seed draws a tilt worth checking
  // The arm's tool frame (what VAL II and the sensor's frame use) stays the nominal one.
  CHECK(cell.X_FT().isApprox(Pose(Eigen::Translation3d(0, 0, s.gripper_length + s.peg_length)), 0));
  // In the flange: the peg's axis tilted by the drawn angle about the drawn horizontal axis; its top offset sideways
  // by the drawn offset at the gripper's end.
  const Eigen::Vector3d axis_F = cell.X_FT_peg().rotation().col(2);
  CHECK(angle_between(axis_F, Eigen::Vector3d::UnitZ()) == Approx(g.tilt).epsilon(1e-12));
  CHECK(axis_F.dot(Eigen::Vector3d(std::cos(g.tilt_axis), std::sin(g.tilt_axis), 0)) == Approx(0).margin(1e-12));
  const Eigen::Vector3d top_F = cell.X_FT_peg() * Eigen::Vector3d(0, 0, -s.peg_length);
  CHECK((top_F - Eigen::Vector3d(g.offset_F.x(), g.offset_F.y(), s.gripper_length)).norm() == Approx(0).margin(1e-12));
  // In the cell, in W: the peg's body carries it (the payload starts sagged on its spring, a translation only).
  const Pose X_WT_arm = cell.X_WT_arm(), X_WT_peg = cell.X_WT_peg();
  CHECK(angle_between(X_WT_arm.rotation().col(2), X_WT_peg.rotation().col(2)) == Approx(g.tilt).epsilon(1e-9));
  const double tip_shift = (X_WT_peg.translation() - X_WT_arm.translation()).head<2>().norm();
  // The tip sits off the nominal one by the tilt over the peg's length and the offset (within their sum).
  CHECK(tip_shift > std::abs(s.peg_length * std::sin(g.tilt) - g.offset_F.norm()) - 1e-4);
  CHECK(tip_shift < s.peg_length * std::sin(g.tilt) + g.offset_F.norm() + 1e-4);
  // The nominal cell (what cell-info reads) knows the bound, not the draw.
  CHECK(cell.settings().grasp_error.tilt == s.grasp_error.tilt);
}

TEST_CASE("no grasp error (0,0) leaves the cell byte for byte as it was", "[quick][world]") {
  sim::CellSettings a = trial_cell(51), b = a;
  b.grasp_error = sim::parse_grasp_error("0,0");
  sim::Cell ca(a), cb(b);
  CHECK(cb.X_FT_peg().isApprox(cb.X_FT(), 0));
  CHECK(cb.X_BT().isApprox(ca.X_BT(), 0));
  for (int i = 0; i < 300; ++i) {
    ca.step();
    cb.step();
  }
  CHECK(ca.X_WT_peg().matrix() == cb.X_WT_peg().matrix());
  CHECK(ca.sensor().settings().phase == cb.sensor().settings().phase);
}
