// SPDX-License-Identifier: Apache-2.0
// Drives a World without the control thread, for tests that need to look inside every step.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>

#include "daemon/control/control_loop.h"
#include "daemon/control/mcomply_law.h"
#include "daemon/control/units.h"
#include "daemon/control/val_motions.h"
#include "sim/wrist_sensor.h"

namespace armmon::test {

/// The paper's command in SI: gains 1 (mm/s)/N and .01 (deg/s)/(N·mm), bias 10 mm/s down, stopping on the z force.
inline daemon::MComplyParameters paper_command(double threshold_N, double timeout) {
  daemon::MComplyParameters p;
  p.accommodation = daemon::from_paper_accommodation(
      daemon::accommodation_from_gains((Vector6() << 1, 1, 1, .01, .01, .01).finished()));
  p.bias = daemon::from_paper_offset((Vector6() << 0, 0, 10, 0, 0, 0).finished());
  p.threshold << 0, 0, threshold_N, 0, 0, 0;
  p.timeout = timeout;
  return p;
}

/// Runs the motion to its end (or max_seconds of simulated time) and returns its completion.
/// on_step runs after every physics step.
inline daemon::Completion run_motion(daemon::World& world, std::unique_ptr<daemon::Motion> motion,
                                     const std::function<void()>& on_step = {}, double max_seconds = 120) {
  world.controller.start(std::move(motion));
  const double t_end = world.cell.time() + max_seconds;
  while (world.controller.busy() && world.cell.time() < t_end) {
    world.controller.before_physics_step(false);
    world.cell.step();
    if (on_step) on_step();
  }
  return world.controller.last_completion();
}

/// Holds the arm still for `seconds` of simulated time.
inline void hold(daemon::World& world, double seconds) {
  const double t_end = world.cell.time() + seconds;
  while (world.cell.time() < t_end) {
    world.controller.before_physics_step(false);
    world.cell.step();
  }
}

/// The mean of the sensor's samples that become available over the next `seconds` of simulated time, holding still.
inline Vector6 mean_of_samples(daemon::World& world, double seconds) {
  Vector6 sum = Vector6::Zero();
  int n = 0;
  std::uint64_t last = 0;
  const double t_end = world.cell.time() + seconds;
  while (world.cell.time() < t_end) {
    world.controller.before_physics_step(false);
    world.cell.step();
    const sim::SensorSample* s = world.cell.sensor().latest_available(world.cell.time());
    if (s && s->sequence != last) {
      last = s->sequence;
      sum += s->wrench_S;
      ++n;
    }
  }
  return sum / std::max(n, 1);
}

/// A straight move of the tool by d_W (m, in W) from where it is commanded, stopping on the given thresholds.
inline daemon::Completion move_by(daemon::World& world, const Eigen::Vector3d& d_W,
                                  const Vector6& thresholds = Vector6::Zero()) {
  const Pose target = Pose(Eigen::Translation3d(d_W)) * world.controller.X_WT_command();
  return run_motion(world, std::make_unique<daemon::StraightMove>(target, thresholds, Pose::Identity()));
}

}  // namespace armmon::test
