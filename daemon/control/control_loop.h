// SPDX-License-Identifier: Apache-2.0
// The control thread (design §1): it alone owns the Bullet cell, the VAL II controller and the arm monitor.
// Other threads (REPL, scripts, TCP sessions) post tasks to it and wait on futures.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>

#include "daemon/control/completion.h"
#include "daemon/control/motion.h"
#include "daemon/control/realtime.h"
#include "daemon/control/robot_settings.h"
#include "daemon/control/step_observer.h"
#include "daemon/control/timing.h"
#include "daemon/control/trace.h"
#include "daemon/control/val_controller.h"
#include "sim/cell.h"

namespace armmon::daemon {

/// Applies a timing's sensor clock to the cell's settings (the cell owns the sensor).
sim::CellSettings with_timing(sim::CellSettings cell, const TimingSettings& timing);

/// Everything the control thread owns.
struct World {
  explicit World(const RobotSettings& settings);
  RobotSettings settings;
  sim::Cell cell;
  ValController controller;
  std::unique_ptr<TraceWriter> trace;  ///< set while a trace is being written
};

class ControlLoop {
 public:
  /// Builds the world on the control thread; throws what the cell's constructor threw (bad settings).
  explicit ControlLoop(const RobotSettings& settings);
  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  /// Runs task on the control thread between physics steps and returns its result through the future.
  template <class F>
  auto post(F task) -> std::future<decltype(task(std::declval<World&>()))> {
    using R = decltype(task(std::declval<World&>()));
    auto promise = std::make_shared<std::promise<R>>();
    auto future = promise->get_future();
    enqueue([promise, task = std::move(task)](World& world) mutable {
      try {
        if constexpr (std::is_void_v<R>) {
          task(world);
          promise->set_value();
        } else {
          promise->set_value(task(world));
        }
      } catch (...) {
        promise->set_exception(std::current_exception());
      }
    });
    return future;
  }

  /// Starts the motion made by `make` (on the control thread); the future holds its completion, or the
  /// MotionError that kept it from starting. The motion's id is given now, on the calling thread: the one this
  /// thread reserved (see MotionIdScope), else the next one.
  std::future<Completion> start_motion(std::function<std::unique_ptr<Motion>(World&)> make);
  /// Stops every motion requested so far (running, or waiting to start) at its next controller cycle, with
  /// `abort`; the arm holds. A motion requested after the call is not touched. Safe from any thread or a signal.
  void request_abort() noexcept { abort_through(issued_.load(std::memory_order_acquire)); }
  /// Stops the motions with ids up to `id` (those requested or reserved by then). Safe from any thread or a signal.
  void abort_through(MotionId id) noexcept {
    MotionId upto = abort_upto_.load(std::memory_order_relaxed);
    while (upto < id && !abort_upto_.compare_exchange_weak(upto, id, std::memory_order_acq_rel)) {
    }
  }
  /// Ends the motions with ids up to `id` at their next controller cycle with a protective stop of `cause` (the
  /// server's sandbox-lost: the client's sandbox process died mid-motion); the arm holds and the stop latches.
  /// Safe from any thread.
  void protective_stop_through(MotionId id, ProtectiveCause cause) noexcept {
    stop_cause_.store(static_cast<int>(cause), std::memory_order_release);
    MotionId upto = stop_upto_.load(std::memory_order_relaxed);
    while (upto < id && !stop_upto_.compare_exchange_weak(upto, id, std::memory_order_acq_rel)) {
    }
  }
  /// An id for a motion that another thread will start (a server hands a session's call to its robot thread):
  /// an abort requested from now on stops it, even before it starts. That thread starts it in a MotionIdScope.
  MotionId reserve_motion_id() noexcept { return issued_.fetch_add(1, std::memory_order_acq_rel) + 1; }
  /// The id of the last motion requested or reserved (0: none yet).
  MotionId last_motion_id() const noexcept { return issued_.load(std::memory_order_acquire); }
  /// Makes the next start_motion on this thread, within the scope, take a reserved id.
  class MotionIdScope {
   public:
    explicit MotionIdScope(MotionId reserved) noexcept;
    ~MotionIdScope();
    MotionIdScope(const MotionIdScope&) = delete;
    MotionIdScope& operator=(const MotionIdScope&) = delete;

   private:
    MotionId previous_;
  };
  Pace pace() const { return pace_; }
  /// What real-time pace was granted (SCHED_FIFO, locked memory), asked on the control thread before the
  /// constructor returned; nothing asked at fast pace. The constructor printed realtime_warning() if refused.
  const RealtimeGrant& realtime_grant() const { return grant_; }
  /// Times the control thread fell more than kMaxBehind behind the wall clock and let it go (real-time pace). A
  /// stall of more than kMaxBehind between two steps while a motion runs (the thread held by a cycle, a task or the
  /// scheduler, not a simulation slower than the wall clock) ends it with a protective stop, cycle-overrun.
  std::uint64_t overruns() const noexcept { return overruns_.load(std::memory_order_relaxed); }
  /// SCHED_FIFO was granted, then given up after kMaxBusy_ns without sleeping.
  bool realtime_dropped() const noexcept { return fifo_dropped_.load(std::memory_order_relaxed); }
  /// At real-time pace: a step later than this is not caught up on (the schedule restarts from now).
  static constexpr std::int64_t kMaxBehind_ns = 100'000'000;
  /// At real-time pace under SCHED_FIFO: running this long without once sleeping (the simulation slower than the
  /// wall clock) drops the thread to normal scheduling, so it cannot starve the machine.
  static constexpr std::int64_t kMaxBusy_ns = 2'000'000'000;
  /// Called on the control thread after every physics step (nullptr: none); see StepObserver. The observer must
  /// outlive the loop or be reset to nullptr first.
  void set_step_observer(StepObserver* observer) noexcept { observer_.store(observer, std::memory_order_release); }

 private:
  void enqueue(std::function<void(World&)> task);
  void run(const RobotSettings& settings, std::promise<void> ready);
  void step_once();
  void run_tasks();

  Pace pace_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void(World&)>> tasks_;
  std::deque<std::function<void(World&)>> batch_;  // control thread: tasks taken from the queue, not yet run
  std::atomic<bool> stopping_{false};
  std::atomic<MotionId> issued_{0};      // the last id given to a motion (requested or reserved)
  std::atomic<MotionId> abort_upto_{0};  // motions with ids up to this one stop
  std::atomic<MotionId> stop_upto_{0};   // motions with ids up to this one end with a protective stop of:
  std::atomic<int> stop_cause_{0};       // a ProtectiveCause
  bool behind_ = false;                  // control thread: at real-time pace a motion's steps stalled
  std::int64_t last_step_ns_ = 0;        // control thread: CLOCK_MONOTONIC at the last step's start
  MotionId running_id_ = 0;              // control thread: the motion the controller runs, or waits to report
  std::atomic<StepObserver*> observer_{nullptr};
  std::unique_ptr<World> world_;
  std::unique_ptr<std::promise<Completion>> motion_promise_;
  // Real-time pace: step k of the schedule is due at wall_origin_ns_ + (k - origin_steps_) * step_ns_ on
  // CLOCK_MONOTONIC, absolute deadlines in whole ns, so no error accumulates.
  RealtimeGrant grant_;
  std::int64_t wall_origin_ns_ = 0;
  std::int64_t origin_steps_ = 0;
  std::int64_t step_ns_ = 1'000'000;
  std::int64_t last_slept_ns_ = 0;
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<bool> fifo_dropped_{false};
};

}  // namespace armmon::daemon
