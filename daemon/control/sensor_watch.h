// SPDX-License-Identifier: Apache-2.0
// The arm monitor's watch over the wrist sensor's sample stream (docs/faults.md): it looks at every physics step
// for a new sample, as the monitor's serial-line handler saw each one arrive, and flags what a working sensor
// cannot give. The rules, with the sensor's settings (paper: 16 ms period, 2 ms delay, +-120 N, +-12 N·m):
//   - sensor-nan:     the newest sample has NaN or infinity on an axis;
//   - sensor-dropout: the newest sample is older than transport_delay + 3 periods (50 ms under paper timing;
//                     a working sensor's newest is at most one period plus its jitter and the delay old);
//   - sensor-spike:   a lone outlier: a sample jumps from the one before it by more than half the range on an
//                     axis (60 N, 6 N·m), and the next sample is back within a quarter of the range of the one
//                     before the jump. A real impact jumps as far (a 40 mm/s press on the block: 128 N in 16 ms)
//                     but stays or saturates, so the jump alone proves nothing; the spike is known one sample late;
//   - sensor-stuck:   6 consecutive samples identical bit for bit on all six axes (a noisy sensor repeats a whole
//                     sample with odds of about 1 in 100 per pair even after 12-bit quantisation, 1e-10 for five
//                     pairs in a row); off when the sensor has no noise.
// The controller (val_controller.h) turns a flag into a protective stop at its next cycle. No allocation.
#pragma once

#include <cstdint>

#include "daemon/control/stop_cause.h"
#include "sim/wrist_sensor.h"

namespace armmon::daemon {

class SensorWatch {
 public:
  /// Identical samples in a row that make a stuck sensor.
  static constexpr int kStuckSamples = 6;
  /// Periods (beyond the transport delay) without a new sample that make a dropout.
  static constexpr double kStalePeriods = 3;
  /// The step between consecutive samples, as a fraction of the range, that makes a spike.
  static constexpr double kSpikeFraction = 0.5;

  SensorWatch() = default;
  /// Sets the rules from the sensor's settings and starts watching at time t (s).
  void reset(const sim::WristSensorSettings& settings, double t) noexcept;
  /// Every physics step, at simulated time t: takes a new sample into account and checks the rules. A flag is
  /// kept (the first one, with its time) until clear_flag().
  void observe(const sim::WristSensor& sensor, double t) noexcept;
  /// The cause flagged since the last clear_flag(), or none.
  ProtectiveCause flagged() const noexcept { return flagged_; }
  /// s: when it was flagged.
  double flagged_at() const noexcept { return flagged_at_; }
  void clear_flag() noexcept { flagged_ = ProtectiveCause::none; }
  /// Whether the condition behind a cause still holds (for clearing a latched stop): a dropout while no fresh
  /// sample came, a stuck sensor while its samples repeat, NaN while the newest reads it. Others: false.
  bool still_holds(ProtectiveCause cause) const noexcept;

 private:
  void flag(ProtectiveCause cause, double t) noexcept;

  double stale_after_ = 0.05;  // s
  Vector6 spike_step_ = Vector6::Constant(60);
  bool stuck_check_ = true;
  double started_ = 0;
  std::uint64_t last_sequence_ = 0;  // of the last new sample seen (0: none)
  Vector6 last_wrench_ = Vector6::Zero();
  bool last_saturated_ = false;
  int repeats_ = 0;  // samples in a row equal to the one before them
  bool spike_candidate_ = false;  // the last new sample jumped: a spike if the next one comes back
  Vector6 before_jump_ = Vector6::Zero();
  bool stale_ = false, nan_ = false;
  ProtectiveCause flagged_ = ProtectiveCause::none;
  double flagged_at_ = -1;
};

}  // namespace armmon::daemon
