// SPDX-License-Identifier: Apache-2.0
// The Astek FS6-120A 6-axis wrist sensor as the arm monitor sees it (paper §II; design §2, §3).
//
// Frames: E is the sensing element (where the physics measures the wrench), S the reporting frame chosen with
// set_reference_frame (by default S = E; the paper put it at the centre of the peg's bottom face, and could only
// translate it; here it may be rotated as well). W is the world.
// Sign: every wrench here is the wrench the environment exerts on the peg (design §3), order (fx fy fz tx ty tz),
// N and N·m. With tool +z along the insertion, the hole's bottom reads negative fz.
//
// Timing: the sensor has its own free-running clock (sim/sensor_clock.h): sample k falls at
// phase + k * period * (1 + rate_error) + its jitter, on no physics step's grid. The first update() at or after that
// time takes it, at that time: the wrench is interpolated linearly between the previous update's and this one's
// (the physics between two steps is not known better). It becomes readable transport_delay later. Times within
// kTimeTolerance count as equal, so a physics clock built by summing steps does not lose a sample to rounding, and a
// sample due on this step's time reads this step's wrench exactly (the `ideal` timing stays synchronous).
//
// Per sample (the instrument, docs/cell.md "The wrist sensor"):
//   raw = calibration * true + bias_drift_rate * t + noise  ->  clip each axis to +-range (flag `saturated`)
//   ->  quantise to the converter's counts over +-range  ->  subtract the NOMINAL payload's weight wrench (from R_WE)
//   ->  subtract the tare offset  ->  move to S.
//
// Allocation happens only in the constructor (the ring of pending samples is sized there); update(),
// latest_available(), tare() and the accessors neither allocate nor throw.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/rng.h"
#include "sim/sensor_clock.h"
#include "sim/sensor_fault.h"
#include "sim/types.h"

namespace armmon::sim {

/// Settings of the wrist sensor. SI units; every vector is in the order (fx fy fz tx ty tz).
struct WristSensorSettings {
  /// s between samples on the sensor's own clock; > 0. The FS6 on the paper's cell: 16 ms.
  double period = 0.016;
  /// s, time of the first sample; in [0, period). The cell draws it at random in [0, period).
  double phase = 0;
  /// How the sensor's clock errs (ideal by default); the `paper` timing sets it (daemon/control/timing.h).
  ClockSettings clock;
  /// The clock's rate error (dimensionless, 1e-6 = 1 ppm), drawn by the cell within clock's bound; |.| < 0.01.
  double rate_error = 0;
  /// Seed of the clock's jitter stream (the cell derives it from its seed).
  std::uint64_t clock_seed = 0;
  /// s from a sample's measurement until the monitor can read it; >= 0 and at most 1000 periods.
  double transport_delay = 0.002;
  /// Standard deviation of the Gaussian noise added to each axis of each sample, N and N·m, in E; >= 0.
  /// Default 0.05 N on fx, fy, 0.1 N on fz, 0.002 N·m on the torques: about one count of a 12-bit converter over a
  /// +-120 N range (0.06 N), with z (the stiff axis of the element) noisier.
  Vector6 noise_stddev = (Vector6() << 0.05, 0.05, 0.1, 0.002, 0.002, 0.002).finished();
  /// Saturation, N and N·m, per axis in E; each > 0 (+infinity: never saturates). Default +-120 N on the forces (the
  /// FS6-120A's name) and +-12 N·m on the torques (our choice: 120 N at a 0.1 m lever).
  Vector6 range = (Vector6() << 120, 120, 120, 12, 12, 12).finished();
  /// kg of the known payload below E (gripper + peg), for gravity compensation; >= 0.
  double payload_mass = 0;
  /// m, the payload's centre of mass from E's origin, expressed in E.
  Eigen::Vector3d payload_com_E = Eigen::Vector3d::Zero();
  /// Subtract the payload's weight wrench, so a still peg in free air reads ~0 at any orientation.
  bool compensate_payload = true;
  /// The instrument's errors (off by default: identity, 0, 0; the cell's --perturb draws them per trial).
  /// Calibration: what the sensor reports per unit of true wrench (gains on the diagonal, cross-talk off it).
  Matrix6 calibration = Matrix6::Identity();
  /// Bits of the converter that digitises each axis over +-range (0: not quantised); at most 24. An axis whose
  /// range is infinite is not quantised.
  int converter_bits = 0;
  /// N/s and N·m/s per axis: the strain gauges' zero drifts linearly with time (warm-up), from 0 at t = 0.
  Vector6 bias_drift_rate = Vector6::Zero();
  /// m/s², gravity expressed in W.
  Eigen::Vector3d gravity_W{0, 0, -9.81};
  /// A fault injected into the output, for tests only (sim/sensor_fault.h); none in a normal run.
  SensorFault fault;
};

/// Throws std::invalid_argument naming the field (and axis) on a bad setting: a NaN or infinity (except +infinity in
/// range), period <= 0, phase outside [0, period), negative delay, noise or mass, range <= 0, or a transport_delay
/// longer than 1000 periods.
void validate(const WristSensorSettings& settings);

/// One sample as the monitor receives it.
struct SensorSample {
  /// s, simulated time of the sample's tick on the sensor's clock (the instant whose wrench it holds, interpolated
  /// between the two updates around it).
  double measured_at = 0;
  /// s, simulated time from which the monitor can read it: measured_at + transport_delay.
  double available_at = 0;
  /// The wrench the environment exerts on the peg, about S's origin, expressed in S; N, N·m. Payload-compensated
  /// (if enabled) and tared. A non-finite true wrench passes through as non-finite, for the monitor to catch.
  Vector6 wrench_S = Vector6::Zero();
  /// True when any raw axis (true + noise, before compensation) was beyond its range; that axis was clipped.
  bool saturated = false;
  /// 1 for the first sample taken, +1 per sample; 0 never names a sample, so it can mean "none seen yet".
  std::uint64_t sequence = 0;
};

class WristSensor {
 public:
  /// Times within this of each other count as equal (s).
  static constexpr double kTimeTolerance = 1e-9;
  /// The most recent samples a tare can average.
  static constexpr std::size_t kTareHistory = 64;

  /// Validates the settings (see validate()) and sizes the sample ring; the only allocating call.
  explicit WristSensor(const WristSensorSettings& settings);

  const WristSensorSettings& settings() const noexcept { return settings_; }

  /// Whether update(t, ...) would take a sample (never for a non-finite t): lets the cell skip computing the true
  /// wrench between samples.
  bool sample_due(double t) const noexcept;

  /// Called every physics step with the simulated time t (s). Takes a sample when one is due and returns true.
  /// @param true_wrench_E what an ideal element reads at t: the wrench the environment exerts on the peg, i.e.
  ///        minus the wrench the flange side applies to the payload through E, about E's origin, expressed in E.
  ///        A still payload in free air reads its own weight wrench here.
  /// @param R_WE orientation of E in W (v_W = R_WE v_E), for payload compensation.
  /// @param rng the noise source; exactly six normal() draws per sample taken, whatever the noise settings, so
  ///        changing noise_stddev does not shift the draws of anything else sharing the generator.
  /// If update() is called late (several sample times passed since the last), one sample is taken (at the newest
  /// tick) and the missed ones are counted in missed_samples(). Remembers t and the wrench, to interpolate from.
  bool update(double t, const Vector6& true_wrench_E, const Eigen::Matrix3d& R_WE, Rng& rng) noexcept;

  /// The newest sample with available_at <= t, or nullptr if none yet. Meant for t at or after the last update();
  /// the pointer stays valid until the next update().
  const SensorSample* latest_available(double t) const noexcept;

  /// The newest sample taken, whether or not it is available yet (for traces), or nullptr.
  const SensorSample* latest_taken() const noexcept;

  /// Zeroes the sensor: the tare offset becomes the mean of the last `samples` samples taken (clamped to
  /// [1, kTareHistory], fewer if fewer were taken), each payload-compensated and in E but before any tare.
  /// Deterministic given the sample history, and immediate: samples taken from now on subtract it; samples already
  /// taken (including pending ones) keep the old offset. Returns how many samples were averaged; 0 leaves the
  /// offset unchanged.
  std::size_t tare(std::size_t samples = 8) noexcept;

  /// Drops the tare offset (back to zero).
  void clear_tare() noexcept { tare_offset_E_.setZero(); }

  /// The wrench subtracted from every sample by tare(), in E; N, N·m.
  const Vector6& tare_offset_E() const noexcept { return tare_offset_E_; }

  /// Reports the wrench about S's origin, expressed in S, where X_ES is the pose of S in E: translated and rotated.
  /// Applies to samples taken from now on. Throws std::invalid_argument if X_ES is not finite or its rotation is
  /// not orthonormal with determinant +1 (to 1e-9).
  void set_reference_frame(const Pose& X_ES);

  /// The pose of the reporting frame S in E (identity by default).
  const Pose& reference_frame() const noexcept { return X_ES_; }

  /// The payload's weight wrench about E's origin, expressed in E, for orientation R_WE (what compensation removes);
  /// zero if compensation is off.
  Vector6 payload_wrench_E(const Eigen::Matrix3d& R_WE) const noexcept;

  /// s, the time the next sample is due.
  double next_sample_time() const noexcept;

  /// The size of one converter count per axis (0 where not quantised), N and N·m.
  Vector6 count_size() const noexcept;

  /// Samples taken so far (the sequence number of the newest).
  std::uint64_t samples_taken() const noexcept { return sequence_; }

  /// Sample times skipped because update() was not called between them.
  std::uint64_t missed_samples() const noexcept { return missed_; }

 private:
  WristSensorSettings settings_;
  Pose X_ES_ = Pose::Identity();
  Vector6 tare_offset_E_ = Vector6::Zero();

  TickClock clock_;
  double last_t_ = -1;                     // the previous update()'s time (-1: none), and its true wrench
  Vector6 last_wrench_E_ = Vector6::Zero();
  std::uint64_t sequence_ = 0;
  std::uint64_t missed_ = 0;
  SensorFaultInjector injector_;

  // Ring of the newest samples, oldest overwritten first; sized in the constructor to hold every sample still in
  // transport plus the newest available one.
  std::vector<SensorSample> ring_;
  std::size_t ring_next_ = 0;   // slot the next sample goes to
  std::size_t ring_count_ = 0;  // filled slots

  // Payload-compensated, untared samples in E, for tare().
  std::array<Vector6, kTareHistory> history_E_{};
  std::size_t history_next_ = 0;
  std::size_t history_count_ = 0;
};

}  // namespace armmon::sim
