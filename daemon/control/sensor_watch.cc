// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/sensor_watch.h"

#include <cmath>

namespace armmon::daemon {

void SensorWatch::reset(const sim::WristSensorSettings& s, double t) noexcept {
  stale_after_ = s.transport_delay + kStalePeriods * s.period;
  for (int i = 0; i < 6; ++i) spike_step_[i] = std::isfinite(s.range[i]) ? kSpikeFraction * s.range[i] : INFINITY;
  stuck_check_ = s.noise_stddev.maxCoeff() > 0;  // without noise a still arm reads the same sample honestly
  started_ = t;
  last_sequence_ = 0;
  repeats_ = 0;
  spike_candidate_ = false;
  stale_ = nan_ = false;
  flagged_ = ProtectiveCause::none;
  flagged_at_ = -1;
}

void SensorWatch::flag(ProtectiveCause cause, double t) noexcept {
  if (flagged_ != ProtectiveCause::none) return;
  flagged_ = cause;
  flagged_at_ = t;
}

void SensorWatch::observe(const sim::WristSensor& sensor, double t) noexcept {
  const sim::SensorSample* sample = sensor.latest_available(t);
  const double tolerance = sim::WristSensor::kTimeTolerance;
  if (sample && sample->sequence != last_sequence_) {
    const bool finite = sample->wrench_S.allFinite();
    nan_ = !finite;
    if (finite && last_sequence_ != 0) {
      // Bit for bit: == on doubles is exact (and a NaN never equals, but a NaN sample is caught first).
      const bool same = sample->wrench_S == last_wrench_ && sample->saturated == last_saturated_;
      repeats_ = same ? repeats_ + 1 : 0;
      // A spike is a lone sample: the one after it is back where the one before it was. A real impact jumps as
      // far but stays (or saturates: sensor-range), so a jump alone proves nothing.
      if (spike_candidate_ &&
          ((sample->wrench_S - before_jump_).cwiseAbs().array() <= 0.5 * spike_step_.array()).all()) {
        flag(ProtectiveCause::sensor_spike, t);
      }
      spike_candidate_ = !sample->saturated &&
                         ((sample->wrench_S - last_wrench_).cwiseAbs().array() > spike_step_.array()).any();
      before_jump_ = last_wrench_;
    } else {
      repeats_ = 0;
      spike_candidate_ = false;
    }
    if (finite) {
      last_wrench_ = sample->wrench_S;
      last_saturated_ = sample->saturated;
    }
    last_sequence_ = sample->sequence;
  }
  const double newest = sample ? sample->measured_at : started_;
  stale_ = t - newest > stale_after_ + tolerance;
  if (nan_) flag(ProtectiveCause::sensor_nan, t);
  if (stale_) flag(ProtectiveCause::sensor_dropout, t);
  if (stuck_check_ && repeats_ >= kStuckSamples - 1) flag(ProtectiveCause::sensor_stuck, t);
}

bool SensorWatch::still_holds(ProtectiveCause cause) const noexcept {
  switch (cause) {
    case ProtectiveCause::sensor_dropout: return stale_;
    case ProtectiveCause::sensor_stuck: return stuck_check_ && repeats_ >= kStuckSamples - 1;
    case ProtectiveCause::sensor_nan: return nan_;
    default: return false;
  }
}

}  // namespace armmon::daemon
