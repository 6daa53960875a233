// SPDX-License-Identifier: Apache-2.0
// The per-cycle functions never touch the heap: the MCOMPLY law, the wrist sensor's update and read, the spatial
// transforms and the Rng, and the controller's cycle for every motion (the motion's result, the ALTER port's step
// limit, the IK and the joint checks).
//
// How: this file replaces the global operator new (every form: plain, array, nothrow, aligned) with one that counts
// calls on the calling thread and forwards to malloc; every operator delete forwards to free. On glibc it also
// interposes malloc, calloc and realloc (forwarding to glibc's own __libc_* entry points, so the heap is unchanged),
// because Eigen's dynamic matrices and C code allocate with malloc, not operator new. Both replacements are
// program-wide, so they are written to be correct allocators for the whole test binary; they are left out under
// sanitizers, which intercept malloc themselves. Counting per thread keeps other threads (Guile's, helpers) out of
// the measurement. A sanity test proves the counters are live.
//
// Only one translation unit of a program may replace operator new or malloc: other tests that want the count
// declare
//   namespace armmon::test { std::size_t allocations_on_this_thread() noexcept; }
// and use it, rather than replacing them again.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/control_loop.h"
#include "daemon/control/mcomply_law.h"
#include "sim/rng.h"
#include "sim/spatial.h"
#include "sim/wrist_sensor.h"

namespace {

// Constant-initialised, so reading it needs no thread_local wrapper and is safe in the earliest allocations.
thread_local std::size_t t_allocations = 0;

void* allocate(std::size_t size, std::size_t alignment) {
  ++t_allocations;
  if (size == 0) size = 1;
  if (alignment > alignof(std::max_align_t)) size = (size + alignment - 1) / alignment * alignment;
  for (;;) {
    void* p = alignment > alignof(std::max_align_t) ? std::aligned_alloc(alignment, size) : std::malloc(size);
    if (p != nullptr) return p;
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();  // may free memory, or throw bad_alloc itself
  }
}

void* allocate_nothrow(std::size_t size, std::size_t alignment) noexcept {
  try {
    return allocate(size, alignment);
  } catch (...) {
    return nullptr;
  }
}

constexpr std::size_t kDefault = alignof(std::max_align_t);

}  // namespace

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define ARMMON_COUNTS_MALLOC 1
// glibc's documented way to replace malloc is to define malloc, free, calloc and realloc in the program; the
// memalign family is left to glibc, which is harmless because everything still lands in glibc's one heap.
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* p, std::size_t size) noexcept;
void __libc_free(void* p) noexcept;

void* malloc(std::size_t size) noexcept {
  ++t_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  ++t_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  ++t_allocations;
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
}
#endif

void* operator new(std::size_t size) { return allocate(size, kDefault); }
void* operator new[](std::size_t size) { return allocate(size, kDefault); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return allocate_nothrow(size, kDefault); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return allocate_nothrow(size, kDefault); }
void* operator new(std::size_t size, std::align_val_t a) { return allocate(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return allocate(size, static_cast<std::size_t>(a)); }
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, static_cast<std::size_t>(a));
}

void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace armmon::test {
/// Heap allocation calls made by the calling thread so far: operator new, and on glibc malloc, calloc and realloc
/// (a new-expression may count twice, once for operator new and once for the malloc under it).
std::size_t allocations_on_this_thread() noexcept { return t_allocations; }
}  // namespace armmon::test

using armmon::JointVector;
using armmon::Matrix6;
using armmon::Pose;
using armmon::Vector6;
using armmon::test::allocations_on_this_thread;
using namespace armmon::daemon;
using namespace armmon::sim;

namespace {

void* volatile g_sink = nullptr;  // makes test allocations escape, so the compiler cannot elide them
volatile double g_checksum = 0;   // keeps results alive

Vector6 v6(double a, double b, double c, double d, double e, double f) {
  return (Vector6() << a, b, c, d, e, f).finished();
}

}  // namespace

TEST_CASE("The allocation counter sees heap allocations", "[quick][no_alloc]") {
  const std::size_t before = allocations_on_this_thread();
  auto* v = new std::vector<double>(100);
  g_sink = v;
  auto aligned = std::make_unique<Eigen::Matrix<double, 8, 8>>();  // Eigen's aligned operator new path
  g_sink = aligned.get();
  void* raw = ::operator new(64, std::align_val_t(64));
  g_sink = raw;
  const bool raw_aligned = reinterpret_cast<std::uintptr_t>(raw) % 64 == 0;
  const std::size_t after_new = allocations_on_this_thread();
  ::operator delete(raw, std::align_val_t(64));
  delete v;
  CHECK(after_new - before >= 3);
  CHECK(raw_aligned);

#ifdef ARMMON_COUNTS_MALLOC
  // Eigen's dynamic matrices go to malloc directly; so does C code. Call through a volatile pointer so the
  // compiler cannot pair up and delete the malloc/free.
  void* (*volatile c_malloc)(std::size_t) = std::malloc;
  const std::size_t before_malloc = allocations_on_this_thread();
  void* m = c_malloc(32);
  g_sink = m;
  std::free(m);
  Eigen::VectorXd dynamic = Eigen::VectorXd::Ones(100);
  g_sink = dynamic.data();
  const std::size_t after_malloc = allocations_on_this_thread();
  CHECK(after_malloc - before_malloc >= 2);
#endif
}

TEST_CASE("mcomply_step performs no heap allocation on any path", "[quick][no_alloc][mcomply]") {
  MComplyParameters dashpot;
  dashpot.accommodation = accommodation_from_gains(v6(1e-3, 1e-3, 1e-3, 0.17, 0.17, 0.17));
  dashpot.accommodation(0, 2) = 2e-4;
  dashpot.bias = v6(0, 0, 0.01, 0, 0, 0);
  dashpot.threshold = v6(0, 0, 30, 0, 0, 0);
  dashpot.constraint = v6(0.05, 0, 0, 0, 0, 0);
  dashpot.max_speed = v6(0.02, 0.02, 0.02, 0.5, 0.5, 0.5);
  dashpot.timeout = 5;
  MComplyParameters spring = dashpot;
  spring.cumulative = false;
  validate(dashpot);
  validate(spring);

  const Vector6 forces[] = {Vector6::Zero(), v6(1, -2, -10, 0.1, 0, 0), v6(0, 0, -31, 0, 0, 0),
                            v6(0, std::nan(""), 0, 0, 0, 0), v6(0, 0, -200, 0, 0, 0)};
  MComplyState states[3];
  states[1].moved = v6(0.06, 0, 0, 0, 0, 0);  // past the constraint
  states[2].elapsed = 10;                      // past the timeout

  double checksum = 0;
  int stops[6] = {0, 0, 0, 0, 0, 0};
  const std::size_t before = allocations_on_this_thread();
  for (int cycle = 0; cycle < 2000; ++cycle) {
    const MComplyParameters& p = (cycle & 1) ? spring : dashpot;
    const Vector6& f = forces[cycle % 5];
    const MComplyState& s = states[cycle % 3];
    const bool saturated = cycle % 7 == 0;
    const bool abort = cycle % 11 == 0;
    const MComplyStep r = mcomply_step(p, s, f, saturated, 0.028, abort);
    checksum += r.alter.sum() + r.moved.sum() + r.axis;
    ++stops[static_cast<int>(r.reason)];
    const MComplyState next = advance(s, r, 0.028);
    checksum += next.elapsed;
    checksum += to_string(r.reason)[0] + to_string(r.cause)[0];
  }
  const std::size_t after = allocations_on_this_thread();
  g_checksum = checksum;

  CHECK(after == before);
  for (int i = 0; i < 6; ++i) CHECK(stops[i] > 0);  // every path was exercised
}

TEST_CASE("The wrist sensor's per-step calls perform no heap allocation", "[quick][no_alloc][wrist_sensor]") {
  WristSensorSettings settings;
  settings.phase = 0.0037;
  settings.transport_delay = 0.05;
  settings.payload_mass = 1.2;
  settings.payload_com_E = Eigen::Vector3d(0, 0, 0.07);
  WristSensor sensor(settings);  // the one allocating call, outside the measurement
  Pose X_ES = Pose::Identity();
  X_ES.translation() = Eigen::Vector3d(0, 0, 0.12);
  sensor.set_reference_frame(X_ES);
  Rng rng = Rng(1).derive(2);
  const Eigen::Matrix3d R_WE = Eigen::AngleAxisd(2.9, Eigen::Vector3d::UnitX()).toRotationMatrix();

  double checksum = 0;
  std::size_t taken = 0;
  const std::size_t before = allocations_on_this_thread();
  double t = 0;
  for (int step = 0; step < 5000; ++step, t += 0.001) {
    const Vector6 truth = v6(0.1, 0, -step * 0.03, 0, 0.01, 0) + sensor.payload_wrench_E(R_WE);
    if (sensor.sample_due(t)) taken += sensor.update(t, truth, R_WE, rng);
    if (const SensorSample* s = sensor.latest_available(t)) checksum += s->wrench_S.sum() + s->saturated;
    if (step == 1000) taken += sensor.tare(16);
  }
  const std::size_t after = allocations_on_this_thread();
  g_checksum = checksum;

  CHECK(after == before);
  CHECK(taken > 300);
}

TEST_CASE("Spatial transforms and the Rng perform no heap allocation", "[quick][no_alloc][spatial]") {
  Rng rng(3);
  double checksum = 0;
  const std::size_t before = allocations_on_this_thread();
  for (int i = 0; i < 1000; ++i) {
    const Vector6 offset = v6(rng.uniform(-1, 1), rng.normal(), 0.1, rng.normal(), 0.2, -0.3);
    const Pose X = pose_from_offset(offset);
    const Vector6 back = offset_from_pose(X);
    const Vector6 W = transform_wrench(X, back);
    const Vector6 V = inverse_transform_twist(X, transform_twist(X, W));
    const Matrix6 T = wrench_transform_matrix(X) + twist_transform_matrix(X);
    checksum += inverse_transform_wrench(X, W).sum() + V.sum() + T.sum();
    checksum += static_cast<double>(rng.derive(static_cast<std::uint64_t>(i)).next_u64() & 1);
  }
  const std::size_t after = allocations_on_this_thread();
  g_checksum = checksum;
  CHECK(after == before);
}

TEST_CASE("The controller's cycle performs no heap allocation while a motion runs",
          "[no_alloc][controller]") {
  RobotSettings settings;
  settings.cell.start_height = 0.060;  // free space
  World world(settings);
  auto run = [&](std::unique_ptr<Motion> motion) {
    world.controller.start(std::move(motion));
    std::size_t allocations = 0;
    int cycles = 0;
    while (world.controller.busy() && cycles < 40) {
      const std::size_t before = allocations_on_this_thread();
      const bool cycled = world.controller.before_physics_step(false);
      const bool still_running = world.controller.busy();  // the cycle that finishes may allocate (its detail)
      const std::size_t after = allocations_on_this_thread();
      if (still_running) allocations += after - before;
      if (cycled) ++cycles;
      world.cell.step();
    }
    const Completion& done = world.controller.last_completion();
    INFO("ended " << to_string(done.outcome) << " " << done.detail);
    CHECK(cycles >= 3);
    return allocations;
  };
  MComplyParameters dashpot;
  dashpot.accommodation = accommodation_from_gains(v6(1e-3, 1e-3, 1e-3, 0.5, 0.5, 0.5));
  dashpot.bias = v6(0, 0.002, 0.004, 0, 0, 0);
  dashpot.timeout = 0.5;
  MComplyParameters spring = dashpot;
  spring.cumulative = false;
  spring.accommodation = Matrix6::Zero();         // the untared payload would read as an offset of several mm
  spring.bias = v6(0, 0.001, 0.0015, 0, 0, 0);  // an offset, within the port's 2 mm step from the start
  CHECK(run(std::make_unique<MComplyMotion>(dashpot, Pose::Identity())) == 0);
  CHECK(run(std::make_unique<MComplyMotion>(spring, pose_from_offset(v6(0, 0, 0.01, 0, 0, 0.3)))) == 0);
  CHECK(run(std::make_unique<Dwell>(0.3)) == 0);
  JointVector q = world.controller.q_command();
  q[0] += 0.05;
  CHECK(run(std::make_unique<JointMove>(q)) == 0);
  const Pose target = world.controller.X_WT_command() * pose_from_offset(v6(0.005, 0, 0, 0, 0, 0));
  CHECK(run(std::make_unique<StraightMove>(target, v6(0, 0, 50, 0, 0, 0), Pose::Identity())) == 0);
}

TEST_CASE("The sensor watch and the fault injectors perform no heap allocation up to the stop",
          "[sim][no_alloc][faults]") {
  // Every injected fault (docs/faults.md), detected by the monitor's watch: each physics step's watch and each
  // cycle's checks allocate nothing; only the cycle that ends the motion may (its completion's sentence).
  for (auto kind : {FaultInjection::Kind::dropout, FaultInjection::Kind::stuck, FaultInjection::Kind::spike,
                    FaultInjection::Kind::nan, FaultInjection::Kind::overrun}) {
    INFO(to_string(kind));
    RobotSettings settings;
    settings.cell.start_height = 0.060;  // free space
    settings.fault = FaultInjection{kind, 0.2};
    World world(settings);
    MComplyParameters p;
    p.bias = v6(0.004, 0, 0, 0, 0, 0);
    p.timeout = 2;
    world.controller.start(std::make_unique<MComplyMotion>(p, Pose::Identity()));
    std::size_t allocations = 0;
    while (world.controller.busy()) {
      const std::size_t before = allocations_on_this_thread();
      world.controller.before_physics_step(false);  // the watch, then the cycle's checks
      const bool still_running = world.controller.busy();
      const std::size_t after = allocations_on_this_thread();
      if (still_running) allocations += after - before;
      world.cell.step();
    }
    CHECK(world.controller.last_completion().outcome == Outcome::protective_stop);
    CHECK(allocations == 0);
  }
  // The sensor's injector, in its update (the cell's step is Bullet's; the sensor alone is measured here).
  for (auto kind : {SensorFaultKind::dropout, SensorFaultKind::stuck, SensorFaultKind::spike, SensorFaultKind::nan}) {
    INFO(to_string(kind));
    WristSensorSettings settings;
    settings.fault = SensorFault{kind, 0.5};
    WristSensor sensor(settings);
    Rng rng(3);
    const Eigen::Matrix3d R_WE = Eigen::Matrix3d::Identity();
    double checksum = 0;
    const std::size_t before = allocations_on_this_thread();
    double t = 0;
    for (int step = 0; step < 2000; ++step, t += 0.001) {
      if (sensor.sample_due(t)) sensor.update(t, v6(0, 0, -step * 0.01, 0, 0, 0), R_WE, rng);
      if (const SensorSample* s = sensor.latest_available(t)) checksum += s->wrench_S.sum();
    }
    const std::size_t after = allocations_on_this_thread();
    g_checksum = checksum;
    CHECK(after == before);
  }
}
