// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/stop_cause.h"

namespace armmon::daemon {

const char* to_string(StopReason reason) noexcept {
  switch (reason) {
    case StopReason::none: return "none";
    case StopReason::force: return "force";
    case StopReason::constraint: return "constraint";
    case StopReason::timeout: return "timeout";
    case StopReason::abort: return "abort";
    case StopReason::protective_stop: return "protective-stop";
  }
  return "unknown";
}

const char* to_string(ProtectiveCause cause) noexcept {
  switch (cause) {
    case ProtectiveCause::none: return "none";
    case ProtectiveCause::sensor_range: return "sensor-range";
    case ProtectiveCause::deviation: return "deviation";
    case ProtectiveCause::non_finite: return "non-finite";
    case ProtectiveCause::joint_limit: return "joint-limit";
    case ProtectiveCause::singularity: return "singularity";
    case ProtectiveCause::unreachable: return "unreachable";
    case ProtectiveCause::offset_limit: return "offset-limit";
    case ProtectiveCause::sensor_dropout: return "sensor-dropout";
    case ProtectiveCause::sensor_stuck: return "sensor-stuck";
    case ProtectiveCause::sensor_spike: return "sensor-spike";
    case ProtectiveCause::sensor_nan: return "sensor-nan";
    case ProtectiveCause::cycle_overrun: return "cycle-overrun";
    case ProtectiveCause::sandbox_lost: return "sandbox-lost";
  }
  return "unknown";
}

const char* how_to_clear(ProtectiveCause cause) noexcept {
  switch (cause) {
    case ProtectiveCause::none: return "nothing is latched";
    case ProtectiveCause::sensor_range:
      return "(clear-protective-stop! 5) backs the tool off along the force, up to 5 mm, until the sensor reads within "
             "its range, then clears; (clear-protective-stop!) alone clears once it does";
    case ProtectiveCause::non_finite: return "(clear-protective-stop!) clears it once the sensor reads finite numbers";
    case ProtectiveCause::deviation:
      return "(clear-protective-stop!) clears it; the next command's deviation counts afresh from where the arm stopped";
    case ProtectiveCause::joint_limit:
      return "(clear-protective-stop!) clears it; then move away from the limit (move-joints)";
    case ProtectiveCause::singularity:
      return "(clear-protective-stop!) clears it; then move away from the singularity (move-joints)";
    case ProtectiveCause::unreachable: return "(clear-protective-stop!) clears it; then command a pose within reach";
    case ProtectiveCause::offset_limit:
      return "(clear-protective-stop!) clears it; then command a slower motion (gain, bias or #:max-speed)";
    case ProtectiveCause::sensor_dropout:
      return "(clear-protective-stop!) clears it once the sensor's samples arrive again";
    case ProtectiveCause::sensor_stuck:
      return "(clear-protective-stop!) clears it once the sensor's samples vary again";
    case ProtectiveCause::sensor_spike:
      return "(clear-protective-stop!) clears it; check the sensor's cable and readings before moving on";
    case ProtectiveCause::sensor_nan:
      return "(clear-protective-stop!) clears it once the sensor reads finite numbers";
    case ProtectiveCause::cycle_overrun:
      return "(clear-protective-stop!) clears it; the controller's cycles run on time again";
    case ProtectiveCause::sandbox_lost:
      return "(clear-protective-stop!) clears it; the client's session lost its definitions";
  }
  return "unknown";
}

}  // namespace armmon::daemon
