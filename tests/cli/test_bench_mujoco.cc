// SPDX-License-Identifier: Apache-2.0
// The MuJoCo side by side (sim/mujoco, daemon/cli/bench.cc) builds the same scene as Bullet's: the payload hangs on
// the same spring at the same place, and a push replayed in MuJoCo along the flange path of a Bullet run ends where
// that run ended. Built only where MuJoCo is (libmujoco-dev).
#if ARMMON_HAVE_MUJOCO
#include <catch2/catch.hpp>

#include <cstdint>

#include "daemon/cli/bench.h"
#include "sim/cell.h"
#include "sim/collision_geometry.h"
#include "sim/mujoco/mujoco_push.h"
#include "sim/push_replay.h"

using namespace armmon;

namespace {

// The recorded push replayed to its end in MuJoCo; returns the step after which MuJoCo first saw a contact.
std::int64_t replay_all(const sim::PushReplay& replay, sim::mujoco::MujocoPush* scene) {
  std::int64_t first_contact = -1;
  const auto steps = static_cast<std::int64_t>(replay.flange.size()) - 1;
  for (std::int64_t k = 0; k < steps; ++k) {
    scene->step(replay.flange[static_cast<std::size_t>(k)]);
    if (first_contact < 0 && scene->contact_count() > 0) first_contact = k + 1;
  }
  return first_contact;
}

}  // namespace

TEST_CASE("mujoco: the payload hangs on the cell's spring where the cell put it, the block is the hull backend's",
          "[quick][mujoco]") {
  sim::CellSettings settings;  // the round peg over its hole
  const sim::Cell cell(settings);
  sim::PushReplay replay = sim::push_replay_bodies(cell);
  replay.flange.assign(301, sim::flange_sample(cell));  // the arm holds still
  sim::mujoco::MujocoSettings verbatim;
  verbatim.merge_edge_pieces = false;
  sim::ShapeStore store;
  CHECK(sim::mujoco::MujocoPush(replay, verbatim).block_pieces() ==
        sim::build_block_shape(cell.hole_geometry(), settings.contact_margin, store)->getNumChildShapes());
  CHECK(sim::mujoco::MujocoPush(replay, verbatim).block_pieces() == 197);
  sim::mujoco::MujocoPush scene(replay);  // merged per edge: 64 edges, the slab and the frame's 4 boxes
  CHECK(scene.block_pieces() == 69);
  CHECK(scene.peg_pieces() == 2);  // the cylinder and the tip's chamfer hull
  for (std::size_t k = 0; k + 1 < replay.flange.size(); ++k) scene.step(replay.flange[k]);
  // Bullet's cell starts the payload sagged by its weight on the spring; in MuJoCo it stays there (a spring 10 %
  // off would move it 7 µm), and the spring reads the weight.
  CHECK((scene.X_WB().translation() - replay.X_WB_start.translation()).norm() < 1e-6);
  const Eigen::Matrix3d R_EW = (replay.flange[0].X_WF * replay.X_FE).rotation().transpose();
  const Eigen::Vector3d weight_E = R_EW * (replay.payload_mass * replay.gravity_W);
  CHECK((scene.wrench_E().head<3>() - weight_E).norm() < 0.01);
  CHECK(scene.wrench_E().tail<3>().norm() < 1e-3);
  CHECK(scene.contact_count() == 0);
}

TEST_CASE("mujoco: the round push replayed in MuJoCo ends on the bottom where the exact backend's did", "[sim][mujoco]") {
  const sim::PushReplay replay = daemon::record_push("round", sim::ContactBackend::exact, 4.0, 1e-3);
  sim::mujoco::MujocoPush scene(replay);
  const std::int64_t first_contact = replay_all(replay, &scene);
  // The first touch on the chamfer within 20 steps (0.2 mm of the 10 mm/s descent) of Bullet's.
  CHECK(std::abs(first_contact - replay.window_start) <= 20);
  const Eigen::Vector3d p = scene.X_HT().translation(), q = replay.X_HT_end.translation();
  CHECK(q.z() > 0.0249);  // Bullet's peg is on the bottom ...
  CHECK(std::abs(p.z() - q.z()) < 20e-6);  // ... and MuJoCo's too
  CHECK(std::abs(p.head<2>().norm() - q.head<2>().norm()) < 60e-6);  // against the same wall (0.25 mm clearance)
  CHECK(std::abs(scene.wrench_E()[2] - replay.wrench_E_end[2]) < 1.5);  // the press, ~20 N
  CHECK(std::abs(scene.wrench_E().head<2>().norm() - replay.wrench_E_end.head<2>().norm()) < 2.0);
}

TEST_CASE("mujoco: the triangle push replayed in MuJoCo stops at the exact backend's depth", "[sim][mujoco]") {
  const sim::PushReplay replay = daemon::record_push("triangle", sim::ContactBackend::exact, 3.0, 1e-3);
  sim::mujoco::MujocoPush scene(replay);
  CHECK(scene.block_pieces() == 3 + 5);  // the hull backend's 14 merged per edge
  const std::int64_t first_contact = replay_all(replay, &scene);
  CHECK(std::abs(first_contact - replay.window_start) <= 20);
  const Eigen::Vector3d p = scene.X_HT().translation(), q = replay.X_HT_end.translation();
  CHECK(std::abs(p.head<2>().norm() - q.head<2>().norm()) < 0.1e-3);
  // The lateral force of a peg held by friction is not determined by the geometry: not compared.
}

// Both engines wedge the triangle 20.5-20.6 mm down, between walls whose normals are 150 degrees apart (within
// friction's 2 atan 0.3 of opposite), MuJoCo by 2 s. MuJoCo's peg then holds; the exact backend's creeps back up
// (20.508 mm at 2 s, 20.449 at 3 s, its sensor's fz turning from the press to -17 N): the wedge's large cancelling
// normal impulses leave a net push out of the hole. A known defect of the exact backend (docs/contact.md, "Known
// limits"), kept visible here: [!mayfail] runs and reports these checks without failing the suite.
TEST_CASE("mujoco: the exact backend's wedged triangle holds its depth as MuJoCo's does", "[sim][mujoco][!mayfail]") {
  const sim::PushReplay replay = daemon::record_push("triangle", sim::ContactBackend::exact, 3.0, 1e-3);
  sim::mujoco::MujocoPush scene(replay);
  replay_all(replay, &scene);
  const Eigen::Vector3d p = scene.X_HT().translation(), q = replay.X_HT_end.translation();
  CHECK(std::abs(p.z() - q.z()) < 50e-6);
  CHECK(std::abs(scene.wrench_E()[2] - replay.wrench_E_end[2]) < 2.0);
}
#endif
