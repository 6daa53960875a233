// SPDX-License-Identifier: Apache-2.0
// The gripper (sim::Cell::open_gripper / close_gripper, docs/cell.md "The gripper") in the cell with the thread: the
// peg screwed a little way in, let go, the wrist turned back, taken again and screwed on. While open the thread
// alone holds the peg and the sensor reads the gripper alone; closed again, the grasp holds and the truth's tip
// frame follows it. And the refusals: a peg that would drop, a peg out of the jaws' reach. On both arms.
#include <catch2/catch.hpp>

#include <cmath>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/units.h"
#include "daemon/control/val_motions.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

RobotSettings thread_settings(sim::ArmModel arm) {
  RobotSettings settings;
  settings.cell.arm.model = arm;
  settings.timing = ideal_timing();
  settings.cell.contact = sim::ContactBackend::exact;
  settings.cell.thread = sim::ThreadSpec{};
  return settings;
}

// The strategy's gains for the round peg (strategy-plan): (mm/s)/N.
constexpr double kGainLateral = 0.294, kGainZ = 0.0543;

MComplyParameters comply(const Vector6& gains, const Vector6& bias_paper, const Vector6& threshold_paper,
                         const Vector6& constraint_paper, double timeout) {
  MComplyParameters p;
  p.accommodation = from_paper_accommodation(accommodation_from_gains(gains));
  p.bias = from_paper_offset(bias_paper);
  p.threshold = from_paper_wrench(threshold_paper);
  p.constraint = from_paper_offset(constraint_paper);
  p.timeout = timeout;
  return p;
}

Completion land(World& world) {
  const Vector6 gains = (Vector6() << kGainLateral, kGainLateral, 0, 0, 0, 0).finished();
  return test::run_motion(world, std::make_unique<MComplyMotion>(
                                     comply(gains, (Vector6() << 0, 0, 5, 0, 0, 0).finished(),
                                            (Vector6() << 0, 0, 10, 0, 0, 0).finished(),
                                            (Vector6() << 0, 0, 40, 0, 0, 0).finished(), 20),
                                     Pose::Identity()));
}

// One 20-degree command screwing in under 5 N, compliant along the axis and laterally, to a 300 N·mm torque stop.
Completion turn_in(World& world) {
  const Vector6 gains = (Vector6() << kGainLateral, kGainLateral, kGainZ, 0, 0, 0).finished();
  return test::run_motion(world, std::make_unique<MComplyMotion>(
                                     comply(gains, (Vector6() << 0, 0, kGainZ * 5, 0, 0, 20).finished(),
                                            (Vector6() << 0, 0, 40, 0, 0, 300).finished(),
                                            (Vector6() << 0, 0, 0, 0, 0, 20).finished(), 20),
                                     Pose::Identity()));
}

// The peg's yaw about the hole's axis (rad, unwrapped from the tip frame in H).
double peg_yaw(const sim::Cell& cell) {
  const Eigen::Matrix3d R = cell.peg_in_hole().X_HT.rotation();
  return std::atan2(R(1, 0) - R(0, 1), R(0, 0) + R(1, 1));
}

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

TEST_CASE("gripper: the peg in the thread stays while open, the sensor reads the gripper alone, the re-made grasp "
          "screws on",
          "[sim][gripper]") {
  // Both arms: the rigid arm's spring is simply not applied while open, the servo arm's coupling leaves the solver.
  const sim::ArmModel arm = GENERATE(sim::ArmModel::rigid, sim::ArmModel::servo);
  INFO("arm " << (arm == sim::ArmModel::servo ? "servo" : "rigid"));
  World world(thread_settings(arm));
  sim::Cell& cell = world.cell;
  // The payload split: a 25 mm steel peg 80 mm long, the gripper the rest of 1.5 kg.
  CHECK(cell.peg_mass() == Approx(7850 * M_PI * 0.0125 * 0.0125 * 0.080).epsilon(1e-9));
  CHECK(cell.gripper_mass() == Approx(1.5 - cell.peg_mass()).epsilon(1e-12));
  CHECK_FALSE(cell.gripper_open());

  // Over the hole, the peg would drop: refused, nothing changes.
  REQUIRE_THROWS_WITH(cell.open_gripper(), Catch::Contains("would drop"));
  CHECK_FALSE(cell.gripper_open());
  REQUIRE_THROWS_WITH(cell.close_gripper(), Catch::Contains("already closed"));

  REQUIRE(land(world).outcome == Outcome::force);
  for (int i = 0; i < 9; ++i) REQUIRE(turn_in(world).outcome == Outcome::constraint);
  const double depth_engaged = cell.peg_in_hole().depth;
  INFO("engaged at " << depth_engaged * 1e3 << " mm");
  REQUIRE(depth_engaged > 3.3e-3);  // past the starts' ramps, on the helix

  cell.open_gripper();
  CHECK(cell.gripper_open());
  REQUIRE_THROWS_WITH(cell.open_gripper(), Catch::Contains("already open"));
  const double depth_open = cell.peg_in_hole().depth, yaw_open = peg_yaw(cell);
  const Pose X_WT_open = cell.X_WT_peg();
  test::hold(world, 1.0);
  // The thread holds it: within a few µm and a tenth of a degree after a second of its own weight.
  CHECK(std::abs(cell.peg_in_hole().depth - depth_open) < 0.02e-3);
  CHECK(std::abs(wrap(peg_yaw(cell) - yaw_open)) < 0.1 * M_PI / 180);
  CHECK((cell.X_WT_peg().translation() - X_WT_open.translation()).norm() < 0.02e-3);
  // The element carries the gripper's weight alone (its force in E is the weight, nothing of the peg's).
  const Eigen::Vector3d weight_E =
      (cell.arm().X_WF() * cell.X_FE()).rotation().transpose() * (cell.gripper_mass() * cell.settings().sensor.gravity_W);
  CHECK((cell.true_wrench_E().head<3>() - weight_E).norm() < 1e-9);

  // The wrist turns back 90 degrees with the jaws open: the peg does not follow.
  JointVector q = world.controller.q_command();
  q[5] -= M_PI / 2;
  REQUIRE(test::run_motion(world, std::make_unique<JointMove>(q)).outcome == Outcome::reached);
  test::hold(world, 0.3);
  CHECK(std::abs(wrap(peg_yaw(cell) - yaw_open)) < 0.2 * M_PI / 180);
  CHECK(std::abs(cell.peg_in_hole().depth - depth_open) < 0.02e-3);

  // Closed again: the grasp is where the peg is, 90 degrees round from the first in the flange's frame.
  const Pose X_FT_before = cell.X_FT_peg();
  cell.close_gripper();
  CHECK_FALSE(cell.gripper_open());
  CHECK(cell.regrasps() == 1);
  const Eigen::Matrix3d turn = X_FT_before.rotation().transpose() * cell.X_FT_peg().rotation();
  CHECK(std::atan2(turn(1, 0), turn(0, 0)) == Approx(M_PI / 2).margin(0.3 * M_PI / 180));
  CHECK((cell.X_FT_peg().translation() - X_FT_before.translation()).norm() < 0.05e-3);
  // The spring carries the gripper's weight as the flange did: no jump in the element's force (the weight in E's
  // axes now, the wrist turned).
  const Eigen::Vector3d weight_E_turned =
      (cell.arm().X_WF() * cell.X_FE()).rotation().transpose() * (cell.gripper_mass() * cell.settings().sensor.gravity_W);
  INFO("element " << cell.true_wrench_E().transpose() << " weight " << weight_E_turned.transpose() << " twist " << cell.peg_twist_W().transpose() << " flange " << cell.flange_twist_W().transpose());
  CHECK((cell.true_wrench_E().head<3>() - weight_E_turned).norm() < 0.05);
  test::hold(world, 0.3);
  CHECK(std::abs(cell.peg_in_hole().depth - depth_open) < 0.05e-3);

  // The re-made grasp holds: screwed on, the peg turns with the tool and advances along the helix.
  const double yaw_closed = peg_yaw(cell), depth_closed = cell.peg_in_hole().depth;
  for (int i = 0; i < 4; ++i) REQUIRE(turn_in(world).outcome == Outcome::constraint);
  const double turned = wrap(peg_yaw(cell) - yaw_closed);
  INFO("turned " << turned * 180 / M_PI << " deg, advanced " << (cell.peg_in_hole().depth - depth_closed) * 1e3 << " mm");
  // Screwing in turns the peg negatively about the hole's z (H's z points into the hole, the tool's too, the turn
  // is about the tool's).
  CHECK(std::abs(turned) > 70 * M_PI / 180);
  CHECK(cell.peg_in_hole().depth - depth_closed == Approx(2.5e-3 * std::abs(turned) / (2 * M_PI)).margin(0.1e-3));
  // The truth's tip frame follows the new grasp: the arm's tool pose and the true one agree (within the spring's
  // deflection) in the hole's axis direction.
  const Pose X_TT = cell.X_WT_arm().inverse() * cell.X_WT_peg();
  CHECK(X_TT.translation().norm() < 0.5e-3);
}

TEST_CASE("gripper: let go in a plain hole the peg falls to the bottom, out of the jaws' reach, and the monitor holds "
          "the arm",
          "[sim][gripper]") {
  const sim::ArmModel arm = GENERATE(sim::ArmModel::rigid, sim::ArmModel::servo);
  INFO("arm " << (arm == sim::ArmModel::servo ? "servo" : "rigid"));
  RobotSettings settings;
  settings.cell.arm.model = arm;
  settings.timing = ideal_timing();
  settings.cell.contact = sim::ContactBackend::exact;
  World world(settings);
  sim::Cell& cell = world.cell;
  // Straight down from over the true hole, 8 mm in.
  const Pose in = cell.X_WH() * Eigen::Translation3d(0, 0, 8e-3);
  REQUIRE(test::run_motion(world, std::make_unique<StraightMove>(in, Vector6::Zero(), Pose::Identity())).outcome ==
          Outcome::reached);
  REQUIRE(cell.peg_in_hole().depth > 7e-3);
  cell.open_gripper();
  // Nothing holds it but the walls: it slides down the clearance to the bottom, 25 mm.
  test::hold(world, 0.5);
  CHECK(cell.peg_in_hole().depth > 24.5e-3);
  CHECK(cell.contact().bottom);
  REQUIRE_THROWS_WITH(cell.close_gripper(), Catch::Contains("left the jaws"));
  CHECK(cell.gripper_open());
  // With the jaws open the monitor refuses any motion but a hold or joint 6 alone.
  REQUIRE_THROWS_WITH(world.controller.start(std::make_unique<StraightMove>(cell.X_WT_arm() * Eigen::Translation3d(0, 0, -0.01),
                                                                          Vector6::Zero(), Pose::Identity())),
                      Catch::Contains("the gripper is open"));
  JointVector q = world.controller.q_command();
  q[4] += 0.1;
  REQUIRE_THROWS_WITH(world.controller.start(std::make_unique<JointMove>(q)), Catch::Contains("the gripper is open"));
  CHECK_FALSE(world.controller.busy());
  REQUIRE(test::run_motion(world, std::make_unique<Dwell>(0.1)).outcome == Outcome::reached);
}
