// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/control_loop.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "daemon/control/timing_options.h"
#include "sim/puma_kinematics.h"

namespace armmon::daemon {

sim::CellSettings with_timing(sim::CellSettings cell, const TimingSettings& timing) {
  cell.physics_step = timing.physics_step;
  cell.sensor.period = timing.sensor_period;
  cell.sensor.transport_delay = timing.sensor_delay;
  cell.random_sensor_phase = timing.random_sensor_phase;
  cell.sensor.clock = timing.sensor_clock;
  if (!timing.random_sensor_phase) cell.sensor.phase = 0;
  return cell;
}

namespace {
sim::ArmConfiguration configuration_or_throw(const std::string& name) {
  const auto config = sim::parse_configuration(name);
  if (!config) throw std::invalid_argument("arm-configuration: expected l|r u|d n|f, e.g. \"lun\"");
  return *config;
}
}  // namespace

namespace {
// Runs before anything is built: a timing the clocks cannot run is refused with one sentence.
const RobotSettings& checked(const RobotSettings& s) {
  validate_timing(s.timing);
  return s;
}
}  // namespace

namespace {
// The cell with its sensor's part of an injected fault (a test's; none otherwise).
sim::CellSettings with_fault(sim::CellSettings cell, const FaultInjection& fault) {
  cell.sensor.fault = sensor_fault(fault);
  return cell;
}
}  // namespace

World::World(const RobotSettings& s)
    : settings(checked(s)),
      cell(with_fault(with_timing(s.cell, s.timing), s.fault)),
      controller(cell, s.timing, s.controller, configuration_or_throw(s.cell.arm_configuration)) {
  // The paper's monitor reported forces at the centre of the peg's bottom face: the sensor frame starts at T.
  cell.sensor().set_reference_frame(cell.X_FT());
  if (s.fault.kind == FaultInjection::Kind::overrun) controller.inject_overrun(s.fault.at);
}

ControlLoop::ControlLoop(const RobotSettings& settings) : pace_(settings.pace) {
  std::promise<void> ready;
  auto built = ready.get_future();
  thread_ = std::thread([this, settings, ready = std::move(ready)]() mutable { run(settings, std::move(ready)); });
  try {
    built.get();
  } catch (...) {
    thread_.join();
    throw;
  }
  if (const std::string warning = realtime_warning(grant_); !warning.empty()) {
    static std::atomic<bool> warned{false};  // once per process: a campaign builds many loops
    if (!warned.exchange(true)) std::fprintf(stderr, "%s\n", warning.c_str());
  }
}

ControlLoop::~ControlLoop() {
  request_abort();
  {
    std::lock_guard<std::mutex> lock(mutex_);  // so a fast-pace wait cannot miss it
    stopping_.store(true, std::memory_order_release);
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ControlLoop::enqueue(std::function<void(World&)> task) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back(std::move(task));
  }
  wake_.notify_all();
}

namespace {
thread_local MotionId t_reserved_motion = 0;  // for this thread's next start_motion (0: take a new id)
}  // namespace

ControlLoop::MotionIdScope::MotionIdScope(MotionId reserved) noexcept : previous_(t_reserved_motion) {
  t_reserved_motion = reserved;
}

ControlLoop::MotionIdScope::~MotionIdScope() { t_reserved_motion = previous_; }

std::future<Completion> ControlLoop::start_motion(std::function<std::unique_ptr<Motion>(World&)> make) {
  MotionId id = t_reserved_motion;
  t_reserved_motion = 0;  // a reserved id names one motion
  if (id == 0) id = reserve_motion_id();
  auto promise = std::make_unique<std::promise<Completion>>();
  auto future = promise->get_future();
  enqueue([this, id, make = std::move(make), promise = std::shared_ptr<std::promise<Completion>>(std::move(promise))](World& world) {
    if (world.controller.busy() || motion_promise_) {
      promise->set_exception(std::make_exception_ptr(MotionError("busy", "another motion is running")));
      return;
    }
    try {
      // An abort requested before now, for this motion, is kept: the motion stops at its first cycle.
      world.controller.start(make(world));
      if (world.trace && world.controller.motion()) world.trace->start_command(world.cell, *world.controller.motion());
      running_id_ = id;
      motion_promise_ = std::make_unique<std::promise<Completion>>(std::move(*promise));
    } catch (...) {
      promise->set_exception(std::current_exception());
    }
  });
  return future;
}

void ControlLoop::run_tasks() {
  if (batch_.empty()) {
    // A try-lock: at real-time pace a poster holding the queue delays its task by a step, never the step.
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock() || tasks_.empty()) return;
    batch_.swap(tasks_);  // a kept deque: a fresh one allocates its map even when empty
  }
  if (pace_ == Pace::fast) {  // all of them: when a command starts in simulated time must not depend on the CPU
    for (auto& task : batch_) task(*world_);
    batch_.clear();
    return;
  }
  // Real time: the clients' tasks get a quarter of the step; the rest wait for the next step, in order, so a burst
  // of requests (32 clients asking the pose) cannot push the step past its deadline.
  const std::int64_t until = monotonic_ns() + step_ns_ / 4;
  do {
    std::function<void(World&)> task = std::move(batch_.front());
    batch_.pop_front();
    task(*world_);
  } while (!batch_.empty() && monotonic_ns() < until);
}

void ControlLoop::step_once() {
  World& world = *world_;
  if (pace_ == Pace::realtime) {
    // A stall: the thread did not come back to the cell for kMaxBehind (a cycle's work, a task or the scheduler
    // held it), so the motion ran blind for several cycles: a protective stop at its next cycle. A simulation that
    // is merely slower than the wall clock falls behind step by step and is not a stall.
    const std::int64_t now = monotonic_ns();
    if (now - last_step_ns_ > kMaxBehind_ns && running_id_ != 0) behind_ = true;
    last_step_ns_ = now;
  }
  const bool abort = running_id_ != 0 && running_id_ <= abort_upto_.load(std::memory_order_acquire);
  ProtectiveCause external = ProtectiveCause::none;
  if (running_id_ != 0 && running_id_ <= stop_upto_.load(std::memory_order_acquire)) {
    external = static_cast<ProtectiveCause>(stop_cause_.load(std::memory_order_acquire));
  } else if (behind_ && running_id_ != 0) {
    external = ProtectiveCause::cycle_overrun;
  }
  if (running_id_ == 0) behind_ = false;
  const bool cycled = world.controller.before_physics_step(abort, external);
  if (cycled) behind_ = false;
  world.cell.step();
  if (cycled && world.trace) world.trace->record(world.cell, world.controller);
  std::chrono::steady_clock::time_point due{};
  if (pace_ == Pace::realtime) {
    // The next step's absolute deadline; a late wake-up does not move the ones after it.
    std::int64_t due_ns = wall_origin_ns_ + (world.cell.steps() - origin_steps_) * step_ns_;
    std::int64_t now = monotonic_ns();
    if (due_ns > now) {
      sleep_until_ns(due_ns);
      last_slept_ns_ = now;
    } else if (grant_.fifo && !fifo_dropped_.load(std::memory_order_relaxed) && now - last_slept_ns_ > kMaxBusy_ns) {
      drop_realtime();  // the simulation is slower than the wall clock: never spin at real-time priority
      fifo_dropped_.store(true, std::memory_order_relaxed);
      static const char kDropped[] =
          "armmon: warning: the control thread ran 2 s without sleeping (the simulation is slower than the wall "
          "clock); dropped SCHED_FIFO so it cannot starve the machine\n";
      (void)!::write(2, kDropped, sizeof kDropped - 1);
    }
    if (now - due_ns > kMaxBehind_ns) {  // too far behind to catch up: the schedule restarts from now
      wall_origin_ns_ = now - (world.cell.steps() - origin_steps_) * step_ns_;
      due_ns = now;
      overruns_.fetch_add(1, std::memory_order_relaxed);
    }
    due = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(due_ns));
  }
  if (StepObserver* observer = observer_.load(std::memory_order_acquire)) {
    observer->after_step(world, pace_ == Pace::realtime ? &due : nullptr);
  }
  // The completion only after the observers have seen the step that ended it: a client told "done" that asks for
  // (status) at once must not read the motion as still running (real time sleeps between the two).
  if (motion_promise_ && !world.controller.busy()) {
    if (world.trace) world.trace->end_command(world.controller.last_completion());
    motion_promise_->set_value(world.controller.last_completion());
    motion_promise_.reset();
    running_id_ = 0;
  }
}

void ControlLoop::run(const RobotSettings& settings, std::promise<void> ready) {
  try {
    world_ = std::make_unique<World>(settings);
  } catch (...) {
    ready.set_exception(std::current_exception());
    return;
  }
  // Never SCHED_FIFO at fast pace: a real-time thread that never sleeps starves the machine.
  if (pace_ == Pace::realtime) grant_ = request_realtime(settings.realtime_priority);
  step_ns_ = std::max<std::int64_t>(1, std::llround(world_->cell.physics_step() * 1e9));
  ready.set_value();
  wall_origin_ns_ = monotonic_ns();
  last_slept_ns_ = wall_origin_ns_;
  last_step_ns_ = wall_origin_ns_;
  origin_steps_ = world_->cell.steps();
  std::int64_t last_cycle = -1;
  for (;;) {
    if (stopping_.load(std::memory_order_acquire)) break;
    if (pace_ == Pace::fast) {  // only fast pace waits on the queue's lock; real time never blocks on it
      std::unique_lock<std::mutex> lock(mutex_);
      const bool idle = !world_->controller.busy() && !motion_promise_ && tasks_.empty() && batch_.empty();
      if (idle) {
        wake_.wait(lock, [this] { return stopping_.load(std::memory_order_relaxed) || !tasks_.empty(); });
        if (stopping_.load(std::memory_order_relaxed)) break;
      }
    }
    // Tasks run between steps: once per controller cycle while a motion runs, at once otherwise.
    const std::int64_t cycle = world_->controller.cycle_index();
    if (!world_->controller.busy() || cycle != last_cycle) {
      run_tasks();
      last_cycle = cycle;
    }
    if (world_->controller.busy() || motion_promise_ || pace_ == Pace::realtime) step_once();
  }
  if (motion_promise_) {
    motion_promise_->set_exception(std::make_exception_ptr(MotionError("shutdown", "the daemon is shutting down")));
  }
  if (world_->trace) world_->trace->flush();
  world_.reset();
}

}  // namespace armmon::daemon
