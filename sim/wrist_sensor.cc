// SPDX-License-Identifier: Apache-2.0
#include "sim/wrist_sensor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "sim/spatial.h"

namespace armmon::sim {
namespace {

constexpr const char* kAxis[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
constexpr double kMaxDelayPeriods = 1000;

[[noreturn]] void fail(const char* field, const char* requirement, double value) {
  char buffer[200];
  std::snprintf(buffer, sizeof buffer, "WristSensorSettings.%s must be %s (got %g)", field, requirement, value);
  throw std::invalid_argument(buffer);
}

void check(bool ok, const char* field, const char* requirement, double value) {
  if (!ok) fail(field, requirement, value);
}

void check_axes(const Vector6& v, const char* field, bool (*ok)(double), const char* requirement) {
  for (int i = 0; i < 6; ++i) {
    if (!ok(v[i])) {
      const std::string name = std::string(field) + "[" + kAxis[i] + "]";
      fail(name.c_str(), requirement, v[i]);
    }
  }
}

void check_vector3(const Eigen::Vector3d& v, const char* field) {
  static constexpr const char* kXyz[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i])) {
      const std::string name = std::string(field) + "." + kXyz[i];
      fail(name.c_str(), "finite", v[i]);
    }
  }
}

std::size_t ring_capacity(const WristSensorSettings& s) {
  // Taken samples are at least period/2 apart (one per update(), and an update at least every period or the
  // sample is missed), so at most 2 * delay / period + 1 are in transport; plus the newest available one and slack.
  return 2 * static_cast<std::size_t>(std::ceil(s.transport_delay / s.period)) + 3;
}

}  // namespace

void validate(const WristSensorSettings& s) {
  check(std::isfinite(s.period) && s.period > 0, "period", "finite and > 0 s", s.period);
  check(std::isfinite(s.phase) && s.phase >= 0 && s.phase < s.period, "phase", "in [0, period) s", s.phase);
  check(std::isfinite(s.transport_delay) && s.transport_delay >= 0, "transport_delay", "finite and >= 0 s",
        s.transport_delay);
  check(s.transport_delay <= kMaxDelayPeriods * s.period, "transport_delay", "at most 1000 periods",
        s.transport_delay);
  check_axes(
      s.noise_stddev, "noise_stddev", [](double x) { return std::isfinite(x) && x >= 0; }, "finite and >= 0");
  // +infinity is allowed: a sensor that never saturates.
  check_axes(
      s.range, "range", [](double x) { return !std::isnan(x) && x > 0; }, "> 0 (or +infinity)");
  check(std::isfinite(s.payload_mass) && s.payload_mass >= 0, "payload_mass", "finite and >= 0 kg", s.payload_mass);
  check_vector3(s.payload_com_E, "payload_com_E");
  check(std::isfinite(s.rate_error) && std::abs(s.rate_error) < 0.01, "rate_error", "finite and within +-1 %",
        s.rate_error);
  check(std::isfinite(s.clock.jitter_stddev) && s.clock.jitter_stddev >= 0 && s.clock.jitter_stddev <= 0.1 * s.period,
        "clock.jitter_stddev", "in [0, period / 10] s", s.clock.jitter_stddev);
  check(s.calibration.allFinite(), "calibration", "finite", s.calibration.sum());
  check(s.converter_bits >= 0 && s.converter_bits <= 24, "converter_bits", "in [0, 24]", s.converter_bits);
  check_axes(
      s.bias_drift_rate, "bias_drift_rate", [](double x) { return std::isfinite(x); }, "finite");
  check_vector3(s.gravity_W, "gravity_W");
  check(std::isfinite(s.fault.at) && s.fault.at >= 0, "fault.at", "finite and >= 0 s", s.fault.at);
}

WristSensor::WristSensor(const WristSensorSettings& settings)
    : settings_(settings),
      clock_(settings.period, settings.phase, settings.rate_error, settings.clock, Rng(settings.clock_seed)),
      injector_(settings.fault) {
  validate(settings_);
  ring_.resize(ring_capacity(settings_));
}

double WristSensor::next_sample_time() const noexcept { return clock_.next(); }

Vector6 WristSensor::count_size() const noexcept {
  Vector6 lsb = Vector6::Zero();
  if (settings_.converter_bits == 0) return lsb;
  for (int i = 0; i < 6; ++i) {
    if (std::isfinite(settings_.range[i])) lsb[i] = 2 * settings_.range[i] / std::ldexp(1.0, settings_.converter_bits);
  }
  return lsb;
}

bool WristSensor::sample_due(double t) const noexcept {
  return std::isfinite(t) && t >= next_sample_time() - kTimeTolerance;
}

Vector6 WristSensor::payload_wrench_E(const Eigen::Matrix3d& R_WE) const noexcept {
  Vector6 W = Vector6::Zero();
  if (!settings_.compensate_payload || settings_.payload_mass == 0) return W;
  const Eigen::Vector3d weight_E = settings_.payload_mass * (R_WE.transpose() * settings_.gravity_W);
  W.head<3>() = weight_E;
  W.tail<3>() = settings_.payload_com_E.cross(weight_E);
  return W;
}

bool WristSensor::update(double t, const Vector6& true_wrench_E, const Eigen::Matrix3d& R_WE, Rng& rng) noexcept {
  const double previous_t = last_t_;
  const Vector6 previous_wrench_E = last_wrench_E_;
  last_t_ = t;
  last_wrench_E_ = true_wrench_E;
  if (!sample_due(t)) return false;

  // The newest tick at or before t; ticks that passed without an update are skipped (the sensor had no wrench).
  double tick = clock_.next();
  clock_.advance();
  while (clock_.next() <= t + kTimeTolerance) {
    ++missed_;
    tick = clock_.next();
    clock_.advance();
  }
  if (injector_.drops(tick)) return false;  // an injected dropout: the monitor receives nothing

  SensorSample& sample = ring_[ring_next_];
  // Between the previous update and this one: the wrench at the tick, interpolated. A tick on this update's time (or
  // without a previous update to interpolate from) reads this update's wrench as it is.
  Vector6 wrench_E = true_wrench_E;
  double measured_at = t;
  if (previous_t >= 0 && tick > previous_t && tick < t - kTimeTolerance) {
    const double f = (tick - previous_t) / (t - previous_t);
    wrench_E = previous_wrench_E + f * (true_wrench_E - previous_wrench_E);
    measured_at = tick;
  }
  sample.measured_at = measured_at;
  sample.available_at = measured_at + settings_.transport_delay;
  sample.saturated = false;
  sample.sequence = ++sequence_;

  const Vector6 sensed_E = settings_.calibration * wrench_E + settings_.bias_drift_rate * measured_at;
  const Vector6 lsb = count_size();
  Vector6 w_E;
  for (int i = 0; i < 6; ++i) {
    double raw = sensed_E[i] + settings_.noise_stddev[i] * rng.normal();
    const double range = settings_.range[i];
    if (raw > range || raw < -range) {  // a NaN compares false: it passes through, unclipped and unflagged
      sample.saturated = true;
      raw = std::clamp(raw, -range, range);
    }
    if (lsb[i] > 0 && std::isfinite(raw)) {
      // Counts from -2^(bits-1) to 2^(bits-1) - 1: the converter's full scale.
      const double half = std::ldexp(1.0, settings_.converter_bits - 1);
      raw = lsb[i] * std::clamp(std::round(raw / lsb[i]), -half, half - 1);
    }
    w_E[i] = raw;
  }
  w_E -= payload_wrench_E(R_WE);

  history_E_[history_next_] = w_E;
  history_next_ = (history_next_ + 1) % kTareHistory;
  history_count_ = std::min(history_count_ + 1, kTareHistory);

  sample.wrench_S = inverse_transform_wrench(X_ES_, w_E - tare_offset_E_);
  injector_.corrupt(measured_at, sample, latest_taken(), settings_.range);

  ring_next_ = (ring_next_ + 1) % ring_.size();
  ring_count_ = std::min(ring_count_ + 1, ring_.size());
  return true;
}

const SensorSample* WristSensor::latest_available(double t) const noexcept {
  const std::size_t n = ring_.size();
  for (std::size_t back = 1; back <= ring_count_; ++back) {
    const SensorSample& s = ring_[(ring_next_ + n - back) % n];
    if (s.available_at <= t + kTimeTolerance) return &s;
  }
  return nullptr;
}

const SensorSample* WristSensor::latest_taken() const noexcept {
  if (ring_count_ == 0) return nullptr;
  return &ring_[(ring_next_ + ring_.size() - 1) % ring_.size()];
}

std::size_t WristSensor::tare(std::size_t samples) noexcept {
  const std::size_t n = std::min(std::clamp<std::size_t>(samples, 1, kTareHistory), history_count_);
  if (n == 0) return 0;
  Vector6 sum = Vector6::Zero();
  for (std::size_t back = 1; back <= n; ++back) sum += history_E_[(history_next_ + kTareHistory - back) % kTareHistory];
  tare_offset_E_ = sum / static_cast<double>(n);
  return n;
}

void WristSensor::set_reference_frame(const Pose& X_ES) {
  if (!X_ES.matrix().allFinite()) throw std::invalid_argument("WristSensor::set_reference_frame: X_ES is not finite");
  const Eigen::Matrix3d R = X_ES.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || std::abs(R.determinant() - 1) > 1e-9) {
    throw std::invalid_argument("WristSensor::set_reference_frame: X_ES's rotation is not a proper rotation");
  }
  X_ES_ = X_ES;
}

}  // namespace armmon::sim
