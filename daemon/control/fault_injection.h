// SPDX-License-Identifier: Apache-2.0
// Faults injected into the cell for tests (docs/faults.md): the command line's `--inject-fault KIND@TIME`, or
// RobotSettings::fault. Off in a normal run: nothing is injected unless a test asks. The sensor's faults go into
// the sensor's output path (sim/sensor_fault.h); a cycle overrun into the controller's cycle (val_controller.h).
#pragma once

#include <string>
#include <string_view>

#include "sim/sensor_fault.h"

namespace armmon::daemon {

struct FaultInjection {
  enum class Kind {
    none,
    dropout,  ///< the sensor stops sending samples
    stuck,    ///< the sensor repeats its last sample bit for bit
    spike,    ///< one sample with a 90 N step on fz
    nan,      ///< the sensor reads NaN
    overrun,  ///< the controller's first cycle at or after `at` takes 2.5 periods (the next tick is missed)
  };
  Kind kind = Kind::none;
  double at = 0;  ///< s of simulated time; finite and >= 0
};

/// "none", "dropout", "stuck", "spike", "nan", "overrun".
const char* to_string(FaultInjection::Kind kind) noexcept;
/// Parses KIND@SECONDS, e.g. "dropout@1.5"; throws std::invalid_argument with a one-line message.
FaultInjection parse_fault_injection(std::string_view text);
/// The part the sensor injects (kind none for a fault that is not the sensor's).
sim::SensorFault sensor_fault(const FaultInjection& fault) noexcept;
/// "KIND@SECONDS" as parsed ("none" for none).
std::string describe(const FaultInjection& fault);

}  // namespace armmon::daemon
