// SPDX-License-Identifier: Apache-2.0
// What the server reads of the cell without waiting on the control thread (design §1: the control thread never
// waits on a client, and a status request never waits for a control cycle):
//   - a status snapshot, rewritten after every physics step (a seqlock: the writer never waits, a reader retries);
//   - a telemetry ring of per-step samples while anyone subscribes (single producer, single consumer; when it is
//     full the control thread drops the sample and counts it);
//   - histograms of how late each physics step and each controller cycle started against the wall clock (real-time
//     pace only), for the benchmark.
// All of it is fixed-size, allocated up front; after_step() does no allocation, no lock and no I/O.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "daemon/control/step_observer.h"

namespace armmon::daemon {

/// One sample of the cell in the Scheme face's units.
struct TelemetrySample {
  double time = 0;                  ///< s of simulated time
  std::int64_t cycle = 0;           ///< controller cycle index
  bool in_motion = false;
  std::array<double, 12> X_WT{};    ///< tool pose in W as the arm knows it: rows 0..2 of the 4x4, translation in mm
  std::array<double, 6> wrench{};   ///< latest sensor sample, N and N·mm, in S (environment on the peg)
  std::array<double, 6> q_deg{};    ///< joint angles, degrees
  std::array<double, 6> tau{};      ///< the motors' joint torques in the last step (motor_torques), N·mm
  int latched_cause = 0;            ///< the latched protective stop's ProtectiveCause (0: none)
};

struct LatenessStats {
  std::uint64_t count = 0;
  double p50 = 0, p99 = 0, max = 0;  ///< s
};

/// One session's telemetry subscription (docs/protocol.md, "Telemetry"): which of the hub's samples it is sent,
/// at its own rate in simulated time. The schedule starts at the first sample sent, then keeps its own beat (30 Hz
/// on 1 ms steps: 33, 33, 34 ms...); after a gap (samples dropped) it starts afresh.
class TelemetrySubscription {
 public:
  enum class Offer { skip, send, drop };

  bool active() const { return period_ > 0; }
  /// Subscribes at hz from simulated time now (or changes the rate).
  void subscribe(double hz, double now);
  /// False when it was not subscribed.
  bool unsubscribe();
  /// What to do with a sample at time: skip it (not due), send it, or drop it (due, but queue_full).
  Offer offer(double time, bool queue_full);
  /// Samples due and dropped over the session.
  std::uint64_t dropped() const { return dropped_; }

 private:
  double period_ = 0;  // s of simulated time; 0: not subscribed
  double next_ = 0;
  bool anchored_ = false;
  std::uint64_t dropped_ = 0;
};

class TelemetryHub final : public StepObserver {
 public:
  TelemetryHub();
  ~TelemetryHub();

  void after_step(const World& world, const std::chrono::steady_clock::time_point* due) noexcept override;

  /// The latest snapshot (false: no step has been observed yet).
  bool snapshot(TelemetrySample& out) const noexcept;

  /// Turns the ring on or off (the io thread's subscriber count went to or from zero).
  void set_streaming(bool on) noexcept { streaming_.store(on, std::memory_order_relaxed); }
  /// Moves every sample in the ring to out (consumer side: one thread only). Returns how many.
  std::size_t drain(std::vector<TelemetrySample>& out);
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

  /// Lateness of step starts and of controller-cycle starts since the last reset.
  LatenessStats step_lateness() const;
  LatenessStats cycle_lateness() const;
  void reset_lateness() noexcept;

 private:
  static constexpr std::size_t kRing = 8192;
  static constexpr std::size_t kBins = 20000;   // 10 µs bins up to 200 ms; the last bin takes the rest
  static constexpr double kBinWidth = 10e-6;    // s
  static constexpr std::size_t kFields = 3 + 12 + 6 + 6 + 1 + 6;

  struct Histogram {
    std::unique_ptr<std::atomic<std::uint32_t>[]> bins{new std::atomic<std::uint32_t>[kBins]};
    std::atomic<std::uint64_t> count{0};
    std::atomic<std::uint64_t> max_ns{0};
    void add(double seconds) noexcept;
    LatenessStats stats() const;
    void reset() noexcept;
  };

  static void pack(const TelemetrySample& s, double* fields) noexcept;
  static void unpack(const double* fields, TelemetrySample& s) noexcept;

  // Snapshot (seqlock).
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<double>, kFields> snapshot_{};

  // Ring.
  std::atomic<bool> streaming_{false};
  std::unique_ptr<double[]> ring_;
  std::atomic<std::uint64_t> head_{0}, tail_{0};
  std::atomic<std::uint64_t> dropped_{0};

  // Lateness.
  Histogram steps_, cycles_;
  double last_step_lateness_ = -1;
  std::int64_t last_cycle_ = -1;
};

}  // namespace armmon::daemon
