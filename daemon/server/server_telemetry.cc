// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/server_telemetry.h"

#include <algorithm>
#include <cmath>

#include "daemon/control/control_loop.h"
#include "daemon/control/units.h"

namespace armmon::daemon {

void TelemetrySubscription::subscribe(double hz, double now) {
  period_ = 1.0 / hz;
  anchored_ = false;
  next_ = now;
}

bool TelemetrySubscription::unsubscribe() {
  const bool was = active();
  period_ = 0;
  return was;
}

TelemetrySubscription::Offer TelemetrySubscription::offer(double time, bool queue_full) {
  if (time + 1e-9 < next_) return Offer::skip;
  const Offer o = queue_full ? Offer::drop : Offer::send;
  if (queue_full) ++dropped_;
  next_ += period_;
  if (!anchored_ || next_ <= time) {
    next_ = time + period_;
    anchored_ = true;
  }
  return o;
}

TelemetryHub::TelemetryHub() : ring_(new double[kRing * kFields]) {
  for (auto& f : snapshot_) f.store(0, std::memory_order_relaxed);
  steps_.reset();
  cycles_.reset();
}

TelemetryHub::~TelemetryHub() = default;

void TelemetryHub::pack(const TelemetrySample& s, double* f) noexcept {
  f[0] = s.time;
  f[1] = static_cast<double>(s.cycle);
  f[2] = s.in_motion ? 1 : 0;
  std::copy(s.X_WT.begin(), s.X_WT.end(), f + 3);
  std::copy(s.wrench.begin(), s.wrench.end(), f + 15);
  std::copy(s.q_deg.begin(), s.q_deg.end(), f + 21);
  f[27] = s.latched_cause;
  std::copy(s.tau.begin(), s.tau.end(), f + 28);
}

void TelemetryHub::unpack(const double* f, TelemetrySample& s) noexcept {
  s.time = f[0];
  s.cycle = static_cast<std::int64_t>(f[1]);
  s.in_motion = f[2] != 0;
  std::copy(f + 3, f + 15, s.X_WT.begin());
  std::copy(f + 15, f + 21, s.wrench.begin());
  std::copy(f + 21, f + 27, s.q_deg.begin());
  s.latched_cause = static_cast<int>(f[27]);
  std::copy(f + 28, f + 34, s.tau.begin());
}

void TelemetryHub::after_step(const World& world, const std::chrono::steady_clock::time_point* due) noexcept {
  // Lateness first, before this call's own work adds to it.
  if (due) {
    const double late = std::chrono::duration<double>(std::chrono::steady_clock::now() - *due).count();
    steps_.add(late);
    const std::int64_t cycle = world.controller.cycle_index();
    // The step that ran cycle N started after the previous call's sleep: its lateness is the one measured then.
    if (cycle != last_cycle_ && last_cycle_ >= 0 && last_step_lateness_ >= 0) cycles_.add(last_step_lateness_);
    last_cycle_ = cycle;
    last_step_lateness_ = late;
  }

  TelemetrySample s;
  s.time = world.cell.time();
  s.cycle = world.controller.cycle_index();
  s.in_motion = world.controller.busy();
  s.latched_cause = static_cast<int>(world.controller.latched_stop().cause);
  // The Scheme face's units, through units.h (fixed-size Eigen values: no allocation).
  const Pose X = pose_to_mm(world.cell.X_WT_arm());
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) s.X_WT[static_cast<std::size_t>(r * 4 + c)] = X(r, c);
  }
  if (const sim::SensorSample* sample = world.cell.sensor().latest_available(s.time)) {
    const Vector6 wrench = to_paper_wrench(sample->wrench_S);
    for (int i = 0; i < 6; ++i) s.wrench[static_cast<std::size_t>(i)] = wrench[i];
  }
  const Vector6 q_deg = joints_to_deg(world.cell.arm().joint_positions());
  for (int i = 0; i < 6; ++i) s.q_deg[static_cast<std::size_t>(i)] = q_deg[i];
  const Vector6 tau = joint_torques_to_paper(world.cell.arm().motor_torques(world.cell.physics_step()));
  for (int i = 0; i < 6; ++i) s.tau[static_cast<std::size_t>(i)] = tau[i];

  double fields[kFields];
  pack(s, fields);
  const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
  seq_.store(seq + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  for (std::size_t i = 0; i < kFields; ++i) snapshot_[i].store(fields[i], std::memory_order_relaxed);
  seq_.store(seq + 2, std::memory_order_release);

  if (streaming_.load(std::memory_order_relaxed)) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= kRing) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
    } else {
      std::copy(fields, fields + kFields, ring_.get() + (head % kRing) * kFields);
      head_.store(head + 1, std::memory_order_release);
    }
  }
}

bool TelemetryHub::snapshot(TelemetrySample& out) const noexcept {
  double fields[kFields];
  for (;;) {
    const std::uint64_t before = seq_.load(std::memory_order_acquire);
    if (before == 0) return false;
    if (before & 1) continue;
    for (std::size_t i = 0; i < kFields; ++i) fields[i] = snapshot_[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (seq_.load(std::memory_order_relaxed) == before) break;
  }
  unpack(fields, out);
  return true;
}

std::size_t TelemetryHub::drain(std::vector<TelemetrySample>& out) {
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  const std::size_t n = static_cast<std::size_t>(head - tail);
  for (; tail != head; ++tail) {
    TelemetrySample s;
    unpack(ring_.get() + (tail % kRing) * kFields, s);
    out.push_back(s);
  }
  tail_.store(tail, std::memory_order_release);
  return n;
}

void TelemetryHub::Histogram::add(double seconds) noexcept {
  const double clamped = std::max(0.0, seconds);
  const auto bin = std::min(kBins - 1, static_cast<std::size_t>(clamped / kBinWidth));
  bins[bin].fetch_add(1, std::memory_order_relaxed);
  count.fetch_add(1, std::memory_order_relaxed);
  const auto ns = static_cast<std::uint64_t>(clamped * 1e9);
  std::uint64_t seen = max_ns.load(std::memory_order_relaxed);
  while (ns > seen && !max_ns.compare_exchange_weak(seen, ns, std::memory_order_relaxed)) {
  }
}

LatenessStats TelemetryHub::Histogram::stats() const {
  LatenessStats s;
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < kBins; ++i) total += bins[i].load(std::memory_order_relaxed);
  s.count = total;
  s.max = static_cast<double>(max_ns.load(std::memory_order_relaxed)) * 1e-9;
  if (total == 0) return s;
  auto quantile = [&](double q) {
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins[i].load(std::memory_order_relaxed);
      if (seen >= rank) return (static_cast<double>(i) + 1) * kBinWidth;  // the bin's upper edge
    }
    return s.max;
  };
  s.p50 = std::min(quantile(0.5), std::max(s.max, kBinWidth));
  s.p99 = std::min(quantile(0.99), std::max(s.max, kBinWidth));
  return s;
}

void TelemetryHub::Histogram::reset() noexcept {
  for (std::size_t i = 0; i < kBins; ++i) bins[i].store(0, std::memory_order_relaxed);
  count.store(0, std::memory_order_relaxed);
  max_ns.store(0, std::memory_order_relaxed);
}

LatenessStats TelemetryHub::step_lateness() const { return steps_.stats(); }
LatenessStats TelemetryHub::cycle_lateness() const { return cycles_.stats(); }

void TelemetryHub::reset_lateness() noexcept {
  steps_.reset();
  cycles_.reset();
}

}  // namespace armmon::daemon
