// SPDX-License-Identifier: Apache-2.0
// Every setting of the robot cell in one value: the simulated cell, the clocks, the VAL II controller and the pace.
// Its own header so that the trace (which writes them out) and the control loop (which builds the world from them)
// both depend on it, and not on each other.
#pragma once

#include "daemon/control/fault_injection.h"
#include "daemon/control/timing.h"
#include "daemon/control/val_controller.h"
#include "sim/cell.h"

namespace armmon::daemon {

struct RobotSettings {
  sim::CellSettings cell;
  TimingSettings timing = paper_timing();
  ControllerSettings controller;
  Pace pace = Pace::fast;
  /// SCHED_FIFO priority the control thread asks at real-time pace (1..99; 0: ask none). Never at fast pace.
  int realtime_priority = 80;
  /// A fault injected for a test (docs/faults.md); none in a normal run.
  FaultInjection fault;
};

}  // namespace armmon::daemon
