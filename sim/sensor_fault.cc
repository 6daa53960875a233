// SPDX-License-Identifier: Apache-2.0
#include "sim/sensor_fault.h"

#include <cmath>
#include <limits>

#include "sim/wrist_sensor.h"

namespace armmon::sim {

const char* to_string(SensorFaultKind kind) noexcept {
  switch (kind) {
    case SensorFaultKind::none: return "none";
    case SensorFaultKind::dropout: return "dropout";
    case SensorFaultKind::stuck: return "stuck";
    case SensorFaultKind::spike: return "spike";
    case SensorFaultKind::nan: return "nan";
  }
  return "unknown";
}

bool parse_sensor_fault_kind(std::string_view name, SensorFaultKind* kind) noexcept {
  for (SensorFaultKind k : {SensorFaultKind::none, SensorFaultKind::dropout, SensorFaultKind::stuck,
                            SensorFaultKind::spike, SensorFaultKind::nan}) {
    if (name == to_string(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

bool SensorFaultInjector::active(double t) const noexcept {
  return fault_.kind != SensorFaultKind::none && t >= fault_.at - WristSensor::kTimeTolerance;
}

bool SensorFaultInjector::drops(double t) const noexcept {
  return fault_.kind == SensorFaultKind::dropout && active(t);
}

void SensorFaultInjector::corrupt(double t, SensorSample& sample, const SensorSample* previous,
                                  const Vector6& range) noexcept {
  if (!active(t)) return;
  switch (fault_.kind) {
    case SensorFaultKind::stuck:
      if (previous) {
        sample.wrench_S = previous->wrench_S;
        sample.saturated = previous->saturated;
      }
      return;
    case SensorFaultKind::spike:
      if (spiked_) return;
      spiked_ = true;
      // Towards the far side of zero, so the spiked reading stays within the range (a step, not a saturation).
      sample.wrench_S[2] += (sample.wrench_S[2] > 0 ? -0.75 : 0.75) * (std::isfinite(range[2]) ? range[2] : 120.0);
      return;
    case SensorFaultKind::nan:
      sample.wrench_S.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    case SensorFaultKind::dropout:
    case SensorFaultKind::none: return;
  }
}

}  // namespace armmon::sim
