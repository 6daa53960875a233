// SPDX-License-Identifier: Apache-2.0
// What the browser's view reads of the cell without waiting on the control thread: a snapshot of poses, the
// sensed wrench, the ALTER offset and (for --scoring yes) the ground truth, rewritten after every physics step
// (a seqlock, as daemon/server's TelemetryHub: the writer never waits, a reader retries). It passes every step
// on to the next observer (the server's telemetry hub), so the control loop keeps its one observer slot.
// after_step() does no allocation, no lock and no I/O.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "daemon/control/step_observer.h"

namespace armmon::daemon::view {

/// One frame of the view, in the paper's units (mm, degrees, N, N·mm, s), poses as rows 0..2 of a 4x4 in W.
struct ViewSample {
  double time = 0;
  double cycle = 0;
  double in_motion = 0;
  std::array<double, 6> q_deg{};       ///< joint angles
  std::array<double, 12> X_WT{};       ///< the tool as the arm knows it (rigid tool)
  std::array<double, 12> X_WS{};       ///< the sensor's reporting frame S
  std::array<double, 6> wrench_S{};    ///< the latest sensor sample the monitor can read, in S
  std::array<double, 6> moved_C{};     ///< the active command's ALTER offset, in C (mm, degrees)
  // Ground truth (sent only when the view shows it):
  std::array<double, 12> X_WT_peg{};   ///< where the peg really is (the wrist spring's deflection included)
  double depth = 0;                    ///< mm into the hole, from the top face to the tip's centre
  double contacts = 0;
  std::array<double, 3> normal_W{};    ///< the deepest contact's normal, pushing the peg out
  double penetration = 0;              ///< mm
  /// Counts changes of the running motion or of the last completion: when it moves, the io side asks the
  /// control loop (a posted task, off the cycle) for the command's text and the completion's reason.
  double command_generation = 0;
};

class ViewObserver final : public StepObserver {
 public:
  explicit ViewObserver(StepObserver* next = nullptr) : next_(next) {}

  void after_step(const World& world, const std::chrono::steady_clock::time_point* due) noexcept override;
  /// The latest snapshot (false: no step has been observed yet). Any thread.
  bool snapshot(ViewSample& out) const noexcept;

 private:
  static constexpr std::size_t kFields = sizeof(ViewSample) / sizeof(double);
  StepObserver* next_;
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<double>, kFields> fields_{};
  // Control thread only.
  const void* last_motion_ = nullptr;
  double last_completion_end_ = -1;
  double generation_ = 0;
};

/// Fills s from the world (control thread, or a task posted to it). Allocation-free.
void sample_world(const World& world, ViewSample& s) noexcept;

}  // namespace armmon::daemon::view
