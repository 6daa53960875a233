// SPDX-License-Identifier: Apache-2.0
// What a motion reports when it ends (libfranka-style: every field with its unit, frame and sign).
#pragma once

#include <cstdint>
#include <string>

#include "daemon/control/stop_cause.h"
#include "sim/error.h"
#include "sim/types.h"

namespace armmon::daemon {

/// Why a motion ended: the law's reasons, plus `reached` for a position move that arrived.
enum class Outcome { reached, force, constraint, timeout, abort, protective_stop };
const char* to_string(Outcome outcome) noexcept;
Outcome outcome_of(StopReason reason) noexcept;

struct Completion {
  Outcome outcome = Outcome::reached;
  int axis = -1;                                      ///< 0..5 (x y z rx ry rz) that decided, or -1
  ProtectiveCause cause = ProtectiveCause::none;      ///< for protective_stop
  std::string detail;                                 ///< a sentence for people, e.g. which joint hit its limit
  Vector6 wrench_C = Vector6::Zero();                 ///< N, N·m: the sample that decided, in the compliance frame C
  double sample_time = -1;                            ///< s: when that sample was measured (-1: none seen)
  Vector6 peak_wrench_C = Vector6::Zero();            ///< N, N·m: the largest |f_i| the monitor saw, per axis, in C
  Vector6 moved_C = Vector6::Zero();                  ///< m, rad: commanded offset, the sum of the increments, in C
  Vector6 displacement_C = Vector6::Zero();           ///< m, rad: the arm's actual offset from the start, in C
  std::int64_t cycles = 0;                            ///< controller cycles the motion ran
  double elapsed = 0;                                 ///< s of simulated time the motion ran
  double end_time = 0;                                ///< s: simulated time at the stop
  /// s: for a fault's protective stop (docs/faults.md), the simulated time its detector fired; -1 otherwise.
  double detected_at = -1;
};

/// A motion that cannot start: nothing has moved. `key` is the Scheme error key (unreachable, joint-limit, ...).
class MotionError : public Error {
 public:
  using Error::Error;
};

}  // namespace armmon::daemon
