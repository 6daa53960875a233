// SPDX-License-Identifier: Apache-2.0
// The simulated cell: the sensor against Bullet's contacts, payload compensation, tight-clearance contact,
// the vision system, determinism and bad settings.
#include <catch2/catch.hpp>

#include "daemon/control/arm_monitor.h"
#include "sim/spatial.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;
using armmon::test::mean_of_samples;
using armmon::test::move_by;

TEST_CASE("static press: the sensor reads the contact force within 2% after tare", "[sim][cell]") {
  RobotSettings settings;
  World world(settings);
  // Over the block's flat top face, away from the hole and its chamfer.
  move_by(world, {0.035, 0, 0});
  test::hold(world, 0.3);
  world.cell.sensor().tare(8);
  move_by(world, {0, 0, -0.029});
  world.controller.settings().linear_speed = 0.001;  // a gentle touch: the monitor's lag costs little force
  const Completion contact = move_by(world, {0, 0, -0.003}, (Vector6() << 0, 0, 3, 0, 0, 0).finished());
  REQUIRE(contact.outcome == Outcome::force);
  // Press 0.1 mm further: about 20 N through the 200 N/mm axial compliance.
  move_by(world, {0, 0, -0.0001});
  test::hold(world, 0.5);
  const Vector6 sensed = mean_of_samples(world, 0.5);
  const Vector6 truth = world.cell.contact().wrench_T;
  INFO("sensed " << sensed.transpose() << "\ntruth " << truth.transpose());
  REQUIRE(truth[2] < -10);
  CHECK(sensed[2] == Approx(truth[2]).epsilon(0.02));
  // Near zero beside the press: friction holds a few hundredths of the normal force laterally.
  CHECK(std::abs(sensed[0]) < 0.03 * std::abs(truth[2]));
  CHECK(std::abs(sensed[1]) < 0.03 * std::abs(truth[2]));
  CHECK(std::abs(sensed[3]) < 0.1);  // N·m
  CHECK(std::abs(sensed[4]) < 0.1);
  CHECK(std::abs(sensed[5]) < 0.01);
}

TEST_CASE("sliding friction: a peg dragged over the top face meets the setting's coefficient, not its square",
          "[sim][cell]") {
  // Bullet combines two bodies' coefficients by their product; the cell must give the pair its setting.
  const auto backend = GENERATE(sim::ContactBackend::hull, sim::ContactBackend::exact);
  RobotSettings settings;
  settings.cell.contact = backend;
  settings.cell.friction = 0.3;
  World world(settings);
  move_by(world, {0.035, 0, 0});
  test::hold(world, 0.3);
  move_by(world, {0, 0, -0.029});
  world.controller.settings().linear_speed = 0.001;
  REQUIRE(move_by(world, {0, 0, -0.003}, (Vector6() << 0, 0, 3, 0, 0, 0).finished()).outcome == Outcome::force);
  move_by(world, {0, 0, -0.0001});  // about 20 N through the axial compliance
  test::hold(world, 0.3);
  // Drag 10 mm along y (away from the hole): the lateral spring takes up the stick, then the tip slides, where
  // the lateral force is the friction cone's edge, mu times the normal force (and never beyond it).
  world.controller.settings().linear_speed = 0.005;
  double most = 0, normal_then = 0;
  const Pose target = Pose(Eigen::Translation3d(0, 0.010, 0)) * world.controller.X_WT_command();
  test::run_motion(world, std::make_unique<StraightMove>(target, Vector6::Zero(), Pose::Identity()), [&] {
    const Vector6& w = world.cell.contact().wrench_T;
    if (std::abs(w[2]) < 10) return;
    const double ratio = std::hypot(w[0], w[1]) / std::abs(w[2]);
    if (ratio > most) most = ratio, normal_then = std::abs(w[2]);
  });
  INFO("backend " << (backend == sim::ContactBackend::exact ? "exact" : "hull") << ": most lateral/normal " << most
                  << " at " << normal_then << " N");
  CHECK(most == Approx(0.3).epsilon(0.08));
}

TEST_CASE("payload compensation: a tilted peg in free air reads near zero", "[sim][cell]") {
  RobotSettings settings;
  settings.cell.start_height = 0.080;
  World world(settings);
  test::hold(world, 0.2);
  const Vector6 still = mean_of_samples(world, 0.3);
  CHECK(still.head<3>().norm() < 0.2);
  // Tilt the tool 30 degrees about its x axis and wait for the payload to settle.
  const Pose tilted = world.controller.X_WT_command() * Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitX());
  REQUIRE(test::run_motion(world, std::make_unique<StraightMove>(tilted, Vector6::Zero(), Pose::Identity())).outcome ==
          Outcome::reached);
  test::hold(world, 0.5);
  const Vector6 sensed = mean_of_samples(world, 0.5);
  INFO("sensed " << sensed.transpose());
  CHECK(sensed.head<3>().norm() < 0.2);
  CHECK(sensed.tail<3>().norm() < 0.02);
  // Without compensation the same pose reads the payload's weight, tilted into E's y: the zero above is the
  // compensation's doing, not a missing weight.
  const Eigen::Matrix3d R_WE = world.cell.arm().X_WF().rotation();  // E sits on the flange, in its axes
  const Vector6 weight_E = world.cell.sensor().payload_wrench_E(R_WE);
  const Vector6 raw_E = world.cell.true_wrench_E();  // the element's reading before noise and compensation
  const double mg = settings.cell.payload_mass * 9.81;
  INFO("raw " << raw_E.transpose() << "\nweight " << weight_E.transpose());
  CHECK(raw_E.head<3>().norm() == Approx(mg).epsilon(0.02));
  CHECK(std::abs(raw_E[1]) == Approx(mg * std::sin(0.5236)).epsilon(0.02));
  CHECK((raw_E - weight_E).head<3>().norm() < 0.2);
  CHECK((raw_E - weight_E).tail<3>().norm() < 0.02);
}

TEST_CASE("contact: a square peg with 0.05 mm clearance slides to the bottom, penetration under a tenth of it",
          "[sim][cell]") {
  RobotSettings settings;
  settings.cell.peg_shape = sim::Rectangle{0.040, 0.040};
  settings.cell.clearance = 0.05e-3;
  settings.cell.contact_margin = 2e-6;
  World world(settings);
  world.controller.settings().linear_speed = 0.010;  // the paper's insertion speed
  double deepest = 0, deepest_in_slide = 0;
  const Completion done = test::run_motion(
      world,
      std::make_unique<StraightMove>(Pose(Eigen::Translation3d(0, 0, -0.0575)) * world.controller.X_WT_command(),
                                     (Vector6() << 0, 0, 25, 0, 0, 0).finished(), Pose::Identity()),
      [&] {
        deepest = std::max(deepest, world.cell.contact().deepest_penetration);
        if (world.cell.peg_in_hole().depth < 0.0245) deepest_in_slide = deepest;
      });
  const sim::PegInHole truth = world.cell.peg_in_hole();
  INFO("outcome " << to_string(done.outcome) << " depth " << truth.depth << " deepest " << deepest
                   << " in the slide " << deepest_in_slide << " force " << done.wrench_C.transpose());
  CHECK(done.outcome == Outcome::force);
  CHECK(truth.depth == Approx(0.025).margin(2e-4));
  CHECK(deepest_in_slide < 0.005e-3);
  CHECK(deepest < 0.005e-3);
}

TEST_CASE("the vision system: errors within the paper's 1/4 inch and 5 degrees, seeded", "[sim][cell]") {
  // Over many trials (seeds): the persistent error fills the paper's bounds and never leaves them (uniform model);
  // every estimate is in the block's plane, turned about the hole's axis only.
  double worst_position = 0, worst_yaw = 0, mean_radius = 0;
  const int trials = 300;
  for (int i = 0; i < trials; ++i) {
    sim::CellSettings settings;
    settings.seed = static_cast<std::uint64_t>(i) + 1;
    sim::Cell cell(settings);
    const sim::VisionError e = cell.drawn().vision;
    const double r = std::hypot(e.x, e.y);
    worst_position = std::max(worst_position, r);
    mean_radius += r / trials;
    worst_yaw = std::max(worst_yaw, std::abs(e.yaw));
    const Pose error = cell.X_WH().inverse() * cell.locate_hole();
    CHECK(std::abs(error.translation().z()) < 1e-12);
    const Eigen::AngleAxisd aa(error.rotation());
    CHECK((aa.angle() < 1e-12 || std::abs(std::abs(aa.axis().z()) - 1) < 1e-9));
  }
  CHECK(worst_position <= 6.35e-3);
  CHECK(worst_position > 6.0e-3);
  CHECK(mean_radius == Approx(2.0 / 3.0 * 6.35e-3).epsilon(0.08));  // uniform in a disc
  CHECK(worst_yaw <= 5 * M_PI / 180 + 1e-12);
  CHECK(worst_yaw > 4.5 * M_PI / 180);

  sim::CellSettings settings;
  sim::Cell same(settings);
  settings.seed = 2;
  sim::Cell other(settings);
  const Pose a = same.locate_hole(), b = sim::Cell(sim::CellSettings{}).locate_hole(), c = other.locate_hole();
  CHECK(a.isApprox(b, 0));
  CHECK_FALSE(a.isApprox(c, 1e-9));

  // A trial is judged under both timings with one vision error: the estimate must not depend on how many noisy
  // sensor samples (or random phases) were drawn before it.
  sim::CellSettings other_timing;
  other_timing.sensor.period = 0.001;
  other_timing.random_sensor_phase = !other_timing.random_sensor_phase;
  other_timing.sensor.clock = sim::ClockSettings{100, 0.05e-3, true};
  sim::Cell stepped(other_timing);
  for (int i = 0; i < 100; ++i) stepped.step();
  CHECK(stepped.locate_hole().isApprox(b, 0));
}

TEST_CASE("determinism: the same seed and commands give identical samples and poses", "[sim][cell]") {
  auto run = [](std::uint64_t seed) {
    RobotSettings settings;
    settings.cell.seed = seed;
    World world(settings);
    std::vector<double> record;
    MComplyParameters p;
    p.accommodation = accommodation_from_gains((Vector6() << 1e-3, 1e-3, 1e-3, 0.57, 0.57, 0.57).finished());
    p.bias << 0, 0, 0.010, 0, 0, 0;
    p.threshold << 0, 0, 30, 0, 0, 0;
    p.timeout = 4;
    test::run_motion(world, std::make_unique<MComplyMotion>(p, Pose::Identity()), [&] {
      const sim::SensorSample* s = world.cell.sensor().latest_taken();
      if (s) record.push_back(s->wrench_S[2]);
      record.push_back(world.cell.X_WT_peg().translation().z());
    });
    return record;
  };
  const auto first = run(7), second = run(7), other = run(8);
  REQUIRE(first.size() == second.size());
  CHECK(first == second);
  CHECK(first != other);
}

TEST_CASE("bad cell settings: a clear error naming the parameter", "[sim][cell]") {
  auto error_of = [](sim::CellSettings s) -> std::string {
    try {
      sim::Cell cell(s);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  sim::CellSettings s;
  s.clearance = -1e-4;
  CHECK_THAT(error_of(s), Catch::Contains("clearance"));
  s = sim::CellSettings{};
  s.peg_tip_chamfer = 0.020;
  CHECK_THAT(error_of(s), Catch::Contains("chamfer"));
  s = sim::CellSettings{};
  s.peg_shape = sim::Polygon{{{0, 0}, {0.04, 0}, {0.02, 0.005}, {0.04, 0.04}, {0, 0.04}}};
  CHECK_THAT(error_of(s), Catch::Contains("convex"));
  s = sim::CellSettings{};
  s.hole_depth = 0.2;
  CHECK_THAT(error_of(s), Catch::Contains("depth"));
  s = sim::CellSettings{};
  s.hole_top_W = Eigen::Vector3d(3, 0, 0.5);
  CHECK_THAT(error_of(s), Catch::Contains("reachable"));
}
