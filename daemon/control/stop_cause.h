// SPDX-License-Identifier: Apache-2.0
// Why a command ended and what tripped a protective stop: the words shared by the MCOMPLY law, the monitor's and
// VAL II's motions, the controller and the completions (one concept, so none of them includes another for it).
#pragma once

namespace armmon::daemon {

/// Why an MCOMPLY command (or any motion) ended.
enum class StopReason {
  none,             ///< still running
  force,            ///< |f_i| > threshold_i (the paper's force guard)
  constraint,       ///< |moved_i| > constraint_i (the paper's position guard)
  timeout,          ///< elapsed >= timeout (the paper's "hung" arm)
  abort,            ///< the client asked to stop
  protective_stop,  ///< a safety limit tripped; see ProtectiveCause
};

/// The safety limit behind a protective stop. mcomply_step() itself reports sensor_range, non_finite and deviation;
/// the others are raised by the controller layers below it (inverse kinematics, joint limits, the ALTER port).
enum class ProtectiveCause {
  none,
  sensor_range,  ///< the wrench sample was saturated
  deviation,     ///< the commanded offset would leave deviation_limit
  non_finite,    ///< NaN or infinity in the wrench, the period or the computed offset
  joint_limit,   ///< a joint would pass its limit
  singularity,   ///< the arm is at or near a singular configuration
  unreachable,   ///< no inverse-kinematics solution for the commanded pose
  offset_limit,  ///< the ALTER port refused the offset (beyond what VAL II accepts)
  // The cell's faults (docs/faults.md): the monitor's detectors (sensor_watch.h), the controller's cycle, the server.
  sensor_dropout,  ///< no new sensor sample for longer than the sensor's period allows
  sensor_stuck,    ///< consecutive samples identical bit for bit, which a noisy sensor cannot give
  sensor_spike,    ///< a step between consecutive samples beyond what the cell can produce
  sensor_nan,      ///< a sample with NaN or infinity in it
  cycle_overrun,   ///< a controller cycle started late past its period's margin (or the real-time pace fell behind)
  sandbox_lost,    ///< the client's sandbox process that ran the motion died
};

/// Lower-case names with hyphens, as the Scheme face spells them as symbols: "none", "force", "constraint",
/// "timeout", "abort", "protective-stop"; "sensor-range", "deviation", "non-finite", "joint-limit",
/// "singularity", "unreachable", "offset-limit", "sensor-dropout", "sensor-stuck", "sensor-spike", "sensor-nan",
/// "cycle-overrun", "sandbox-lost". "unknown" for an out-of-range value. Static strings.
const char* to_string(StopReason reason) noexcept;
const char* to_string(ProtectiveCause cause) noexcept;

/// What clears a latched protective stop of this cause, as the completion's `clear` says: a static sentence.
const char* how_to_clear(ProtectiveCause cause) noexcept;

}  // namespace armmon::daemon
