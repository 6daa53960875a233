// SPDX-License-Identifier: Apache-2.0
// The cell's push rebuilt in MuJoCo (issue #11's side by side; optional: built only where MuJoCo is installed).
// The bodies come from the same builders as Bullet's: the block is the hull backend's compound (build_block_shape,
// every box and hull a MuJoCo box or convex mesh; by default merged per edge of the hole, MujocoSettings::
// merge_edge_pieces), the payload the peg's compound (build_peg_shape:
// a cylinder and a chamfer hull for the round peg, one hull otherwise) at its mass and inertia, the table as the
// cell's. The arm is NOT simulated: the wrist spring's flange end follows the path a Bullet run recorded
// (sim/push_replay.h), and the spring is the cell's own law (sim/wrist_spring.h), applied explicitly as in Cell.
// MuJoCo 2.2.2 has no signed-distance collisions; its mesh and primitive pairs give one contact point each.
#pragma once

#include <memory>
#include <string>

#include "sim/push_replay.h"
#include "sim/types.h"

struct mjModel_;
struct mjData_;

namespace armmon::sim::mujoco {

/// The contact settings: MuJoCo's soft constraints made as hard as its docs allow at the step.
struct MujocoSettings {
  const char* integrator = "Euler";  ///< semi-implicit Euler, MuJoCo's default (the spring is applied explicitly)
  const char* solver = "Newton";
  int iterations = 50;
  double tolerance = 1e-10;
  const char* cone = "elliptic";  ///< the true Coulomb cone (Bullet: two friction directions)
  double impratio = 1;
  int noslip_iterations = 0;
  /// solref's time constant in steps: MuJoCo's docs ask for at least 2 (stiffer is unstable); damping ratio 1.
  double solref_steps = 2;
  double solref_damping = 1;
  /// solimp (dmin, dmax, width in m, midpoint, power): near-hard at any depth; MuJoCo's default is .9 .95 .001.
  double solimp[5] = {0.99, 0.999, 1e-4, 0.5, 2};
  /// The block as MuJoCo's best model of it rather than the hull backend's 197 pieces: per edge of the hole's
  /// outline, its wall box, the box beside its chamfer and its chamfer wedge become one convex mesh (their hull: for
  /// a convex hole it lies in the material behind that edge's wall and chamfer planes, so it is exact), 64 + 5
  /// pieces for the round hole, 3 + 5 for the triangle's. Pieces that do not fit an edge stay as they are.
  bool merge_edge_pieces = true;
};

class MujocoPush {
 public:
  /// Builds the MJCF and the model; the payload starts at replay.X_WB_start. Throws std::runtime_error with
  /// MuJoCo's message if the model does not load.
  explicit MujocoPush(const PushReplay& replay, const MujocoSettings& settings = {});
  ~MujocoPush();
  MujocoPush(const MujocoPush&) = delete;
  MujocoPush& operator=(const MujocoPush&) = delete;

  /// The MJCF the model was loaded from.
  const std::string& mjcf() const { return mjcf_; }
  int block_pieces() const { return block_pieces_; }
  int peg_pieces() const { return peg_pieces_; }
  /// One step: the spring's wrench from the payload's state and the flange's (applied through the step), mj_step.
  void step(const FlangeSample& flange);
  /// Truth after the last step.
  Pose X_WB() const;
  Pose X_HT() const;
  int contact_count() const;         ///< contacts between the payload and the block or table
  double deepest_penetration() const;  ///< m, >= 0
  const Vector6& wrench_E() const { return wrench_E_; }  ///< the spring's of the last step, the sensor's convention
  /// MuJoCo's own timers (mjcb_time, process-wide; ~10 clock reads a step): on for a profile run, off for a timed one.
  static void set_timers(bool on);
  /// Since the model was made: the share of mj_step's time in collision detection and in the constraint solver,
  /// and the solver's mean iterations a step.
  double collision_share() const;
  double solver_share() const;
  double mean_solver_iterations() const { return steps_ ? static_cast<double>(solver_iterations_) / steps_ : 0.0; }
  /// "MuJoCo 2.2.2, Euler integrator, Newton solver (...), elliptic cone, ..." for the bench's header.
  static std::string describe(const MujocoSettings& settings, double physics_step);

 private:
  PushReplay bodies_;  // the recording's bodies and spring (its path is left out)
  MujocoSettings settings_;
  std::string mjcf_;
  int block_pieces_ = 0, peg_pieces_ = 0;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  int payload_body_ = -1;
  Vector6 wrench_E_ = Vector6::Zero();
  long steps_ = 0, solver_iterations_ = 0;
};

}  // namespace armmon::sim::mujoco
