// SPDX-License-Identifier: Apache-2.0
// Faults injected into the wrist sensor's output, for tests of the monitor's detectors (docs/faults.md). Off
// unless a test asks for one (`--inject-fault KIND@TIME`, or RobotSettings::fault): a normal run never has one.
// The injector sits in the sensor's output path (WristSensor::update): what the monitor receives is changed, the
// physics is not.
#pragma once

#include <string_view>

#include "sim/types.h"

namespace armmon::sim {

struct SensorSample;

enum class SensorFaultKind {
  none,
  dropout,  ///< from `at` on, no sample is taken: the monitor keeps the last one, growing older
  stuck,    ///< from `at` on, every sample repeats the previous one bit for bit (a frozen output register)
  spike,    ///< the first sample at or after `at` has a step of 3/4 of the range added on fz, towards its far side
  nan,      ///< from `at` on, every sample reads NaN on every axis
};

/// "none", "dropout", "stuck", "spike", "nan" (static strings).
const char* to_string(SensorFaultKind kind) noexcept;
/// Parses one of the names above; false for anything else.
bool parse_sensor_fault_kind(std::string_view name, SensorFaultKind* kind) noexcept;

struct SensorFault {
  SensorFaultKind kind = SensorFaultKind::none;
  double at = 0;  ///< s of simulated time the fault starts; finite and >= 0
};

/// Applies a SensorFault to the samples as the sensor takes them. No allocation, no throw.
class SensorFaultInjector {
 public:
  explicit SensorFaultInjector(const SensorFault& fault = {}) noexcept : fault_(fault) {}
  /// True when a sample due at t is not taken (dropout).
  bool drops(double t) const noexcept;
  /// Changes the sample just taken at t (stuck, spike, nan); previous is the sample taken before it, or nullptr.
  /// range: the sensor's per-axis range (N, N·m), for the spike's size.
  void corrupt(double t, SensorSample& sample, const SensorSample* previous, const Vector6& range) noexcept;
  const SensorFault& fault() const noexcept { return fault_; }

 private:
  bool active(double t) const noexcept;
  SensorFault fault_;
  bool spiked_ = false;
};

}  // namespace armmon::sim
