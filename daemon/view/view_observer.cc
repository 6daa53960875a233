// SPDX-License-Identifier: Apache-2.0
#include "daemon/view/view_observer.h"

#include <cstring>
#include <type_traits>

#include "daemon/control/control_loop.h"
#include "daemon/control/units.h"
#include "sim/spatial.h"

namespace armmon::daemon::view {
namespace {

static_assert(std::is_trivially_copyable_v<ViewSample> && sizeof(ViewSample) % sizeof(double) == 0,
              "ViewSample is copied field by field as doubles");

void put_pose_mm(const Pose& X_m, std::array<double, 12>& out) noexcept {
  const Pose X = pose_to_mm(X_m);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out[static_cast<std::size_t>(r * 4 + c)] = X(r, c);
  }
}

}  // namespace

void sample_world(const World& world, ViewSample& s) noexcept {
  const sim::Cell& cell = world.cell;
  s.time = cell.time();
  s.cycle = static_cast<double>(world.controller.cycle_index());
  s.in_motion = world.controller.busy() ? 1 : 0;
  const Vector6 q = joints_to_deg(cell.arm().joint_positions());
  for (int i = 0; i < 6; ++i) s.q_deg[static_cast<std::size_t>(i)] = q[i];
  const Pose X_WT = cell.X_WT_arm();
  put_pose_mm(X_WT, s.X_WT);
  put_pose_mm(X_WT * cell.X_FT().inverse() * cell.sensor().reference_frame(), s.X_WS);
  s.wrench_S = {};
  if (const sim::SensorSample* sample = cell.sensor().latest_available(s.time)) {
    const Vector6 w = to_paper_wrench(sample->wrench_S);
    for (int i = 0; i < 6; ++i) s.wrench_S[static_cast<std::size_t>(i)] = w[i];
  }
  const Vector6 moved = world.controller.busy() ? to_paper_offset(world.controller.report().moved_C) : Vector6::Zero();
  for (int i = 0; i < 6; ++i) s.moved_C[static_cast<std::size_t>(i)] = moved[i];
  const Pose X_WT_peg = cell.X_WT_peg();
  put_pose_mm(X_WT_peg, s.X_WT_peg);
  s.depth = to_mm((cell.X_WH().inverse() * X_WT_peg).translation().z());  // peg_in_hole()'s depth, without its yaw
  const sim::ContactSummary& contact = cell.contact();
  s.contacts = contact.count;
  for (int i = 0; i < 3; ++i) s.normal_W[static_cast<std::size_t>(i)] = contact.deepest_normal_W[i];
  s.penetration = to_mm(contact.deepest_penetration);
}

void ViewObserver::after_step(const World& world, const std::chrono::steady_clock::time_point* due) noexcept {
  if (next_) next_->after_step(world, due);  // the telemetry hub first: its lateness figures are the benchmark's
  ViewSample s;
  sample_world(world, s);
  const void* motion = world.controller.motion();
  const double end = world.controller.last_completion().end_time;
  if (motion != last_motion_ || end != last_completion_end_) {
    last_motion_ = motion;
    last_completion_end_ = end;
    generation_ += 1;
  }
  s.command_generation = generation_;
  double fields[kFields];
  std::memcpy(fields, &s, sizeof s);
  const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
  seq_.store(seq + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  for (std::size_t i = 0; i < kFields; ++i) fields_[i].store(fields[i], std::memory_order_relaxed);
  seq_.store(seq + 2, std::memory_order_release);
}

bool ViewObserver::snapshot(ViewSample& out) const noexcept {
  double fields[kFields];
  for (;;) {
    const std::uint64_t before = seq_.load(std::memory_order_acquire);
    if (before == 0) return false;
    if (before & 1) continue;
    for (std::size_t i = 0; i < kFields; ++i) fields[i] = fields_[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (seq_.load(std::memory_order_relaxed) == before) break;
  }
  std::memcpy(&out, fields, sizeof out);
  return true;
}

}  // namespace armmon::daemon::view
