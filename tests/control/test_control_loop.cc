// SPDX-License-Identifier: Apache-2.0
// The control thread (daemon/control/control_loop.h): tasks run between physics steps, motion ids and the abort,
// the two paces.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>
#include <vector>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/control_loop.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

RobotSettings free_space_settings(Pace pace = Pace::fast) {
  RobotSettings s;
  s.cell.start_height = 0.060;  // well clear of the block
  s.pace = pace;
  return s;
}

// Holds the control thread inside a task until release(), so what is posted meanwhile queues behind it.
struct Blocker {
  std::promise<void> gate;
  std::shared_future<void> opened = gate.get_future().share();
  std::future<void> done;
  explicit Blocker(ControlLoop& loop) {
    std::shared_future<void> wait = opened;
    done = loop.post([wait](World&) { wait.wait(); });
  }
  void release() {
    gate.set_value();
    done.get();
  }
};

std::unique_ptr<Motion> long_mcomply() {
  MComplyParameters p;
  p.bias = (Vector6() << 0, 0, 0.001, 0, 0, 0).finished();
  p.timeout = 5;  // far longer than any abort takes: a lost abort shows as `timeout`, not as a hung test
  return std::make_unique<MComplyMotion>(p, Pose::Identity());
}

}  // namespace

TEST_CASE("control loop: tasks run on the control thread, between steps, in order", "[quick][control_loop]") {
  ControlLoop loop(free_space_settings());
  CHECK(loop.post([](World&) { return std::this_thread::get_id(); }).get() != std::this_thread::get_id());
  std::vector<std::future<std::int64_t>> steps;
  auto motion = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.3); });
  for (int i = 0; i < 20; ++i) {
    steps.push_back(loop.post([](World& w) { return w.cell.steps(); }));
  }
  std::int64_t last = -1;
  for (auto& f : steps) {
    const std::int64_t s = f.get();
    CHECK(s >= last);  // in the order posted; a whole number of steps, never inside one
    last = s;
  }
  CHECK(motion.get().outcome == Outcome::reached);
  // A task's exception reaches its future; the loop goes on.
  auto failing = loop.post([](World&) -> int { throw std::runtime_error("task failed"); });
  CHECK_THROWS_WITH(failing.get(), "task failed");
  CHECK(loop.post([](World&) { return 7; }).get() == 7);
}

TEST_CASE("control loop: while a motion runs, tasks run once per controller cycle", "[quick][control_loop]") {
  ControlLoop loop(free_space_settings());
  auto motion = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.5); });
  std::vector<std::int64_t> cycles;
  for (int i = 0; i < 5; ++i) cycles.push_back(loop.post([](World& w) { return w.controller.cycle_index(); }).get());
  for (std::size_t i = 1; i < cycles.size(); ++i) CHECK(cycles[i] > cycles[i - 1]);  // the motion went on between
  CHECK(motion.get().outcome == Outcome::reached);
}

TEST_CASE("control loop: fast pace stands still between commands, real time follows the clock",
          "[quick][control_loop]") {
  {
    ControlLoop loop(free_space_settings(Pace::fast));
    const double t0 = loop.post([](World& w) { return w.cell.time(); }).get();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    CHECK(loop.post([](World& w) { return w.cell.time(); }).get() == t0);
  }
  {
    const auto wall0 = std::chrono::steady_clock::now();  // before the loop's own clock starts
    ControlLoop loop(free_space_settings(Pace::realtime));
    const double t0 = loop.post([](World& w) { return w.cell.time(); }).get();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const double t1 = loop.post([](World& w) { return w.cell.time(); }).get();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    CHECK(t1 > t0 + 0.02);          // the world kept running with no command (generous: the machine is shared)
    CHECK(t1 - t0 <= wall + 0.005);  // and never ahead of the wall clock
  }
}

TEST_CASE("control loop: an abort stops its motion and not the next one", "[quick][control_loop][abort]") {
  ControlLoop loop(free_space_settings());
  SECTION("requested while the motion runs") {
    auto first = loop.start_motion([](World&) { return long_mcomply(); });
    while (loop.post([](World& w) { return w.controller.busy(); }).get() == false) {
    }
    loop.request_abort();
    const Completion one = first.get();
    auto second = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.2); });
    const Completion two = second.get();
    CHECK(one.outcome == Outcome::abort);
    CHECK(two.outcome == Outcome::reached);
    CHECK(two.cycles >= 6);
  }
  SECTION("requested before the motion starts: it starts, and stops at its first cycle") {
    Blocker blocker(loop);  // the control thread is busy: the motion waits to start
    auto first = loop.start_motion([](World&) { return long_mcomply(); });
    loop.request_abort();
    blocker.release();
    const Completion one = first.get();
    // started at once after the first's call returned: an abort meant for the first does not reach it
    auto second = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.2); });
    const Completion two = second.get();
    CHECK(one.outcome == Outcome::abort);
    CHECK(one.cycles == 0);
    CHECK(two.outcome == Outcome::reached);
    CHECK(two.cycles >= 6);
  }
  SECTION("requested while idle: the next motion runs") {
    loop.post([](World&) {}).get();
    loop.request_abort();
    const Completion one = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.1); }).get();
    CHECK(one.outcome == Outcome::reached);
  }
  SECTION("queued behind it: the first stops, the second (requested after the abort) runs to its end") {
    Blocker blocker(loop);
    auto first = loop.start_motion([](World&) { return std::make_unique<Dwell>(5.0); });
    loop.request_abort();
    const MotionId aborted_through = loop.last_motion_id();
    blocker.release();
    CHECK(first.get().outcome == Outcome::abort);
    const Completion two = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.2); }).get();
    CHECK(two.outcome == Outcome::reached);
    CHECK(loop.last_motion_id() == aborted_through + 1);
  }
}

TEST_CASE("control loop: a reserved motion id is stopped by an abort before its thread starts it",
          "[quick][control_loop][abort]") {
  ControlLoop loop(free_space_settings());
  const MotionId id = loop.reserve_motion_id();
  loop.abort_through(id);  // e.g. a server stopping a session's call still on its way to the robot thread
  Completion reserved, next;
  std::thread robot([&] {
    {
      const ControlLoop::MotionIdScope scope(id);
      reserved = loop.start_motion([](World&) { return long_mcomply(); }).get();
    }
    next = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.1); }).get();  // a new id
  });
  robot.join();
  CHECK(reserved.outcome == Outcome::abort);
  CHECK(next.outcome == Outcome::reached);
}

namespace {

// Records whether the last step an observer saw had a motion running.
struct BusyObserver final : StepObserver {
  std::atomic<bool> busy{false};
  void after_step(const World& world, const std::chrono::steady_clock::time_point*) noexcept override {
    busy.store(world.controller.busy(), std::memory_order_release);
  }
};

}  // namespace

TEST_CASE("control loop: a motion's completion follows the observers' view of the step that ended it",
          "[quick][control_loop]") {
  // The telemetry (status's in-motion) is an observer: a client told "done" must not read the motion as running.
  // Real time sleeps between a step and its observers, so a completion sent before them is seen first.
  ControlLoop loop(free_space_settings(Pace::realtime));
  BusyObserver observer;
  loop.set_step_observer(&observer);
  for (int i = 0; i < 20; ++i) {
    const Completion done = loop.start_motion([](World&) { return std::make_unique<Dwell>(0.005); }).get();
    REQUIRE(done.outcome == Outcome::reached);
    CHECK_FALSE(observer.busy.load(std::memory_order_acquire));
  }
  loop.set_step_observer(nullptr);
}
