// SPDX-License-Identifier: Apache-2.0
// Clocks of the cell (design §2): each part has its own period, phase and delay, all in simulated time.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "sim/sensor_clock.h"

namespace armmon::daemon {

enum class Pace { fast, realtime };

struct TimingSettings {
  std::string name = "paper";
  double physics_step = 0.001;       ///< s
  double alter_period = 0.028;       ///< s between VAL II polls of the ALTER port
  bool random_alter_phase = true;    ///< the poll's phase is drawn from the cell's generator
  double sensor_period = 0.016;      ///< s
  bool random_sensor_phase = true;
  double sensor_delay = 0.002;       ///< s of transport delay from the sensor to the monitor
  /// The parts' free-running clocks (sim/sensor_clock.h; docs/cell.md "Clocks"). The sensor: a crystal-timed
  /// processor (+-100 ppm) whose sampling loop starts each period when the last one ended, each period varying by
  /// 0.2 ms (its conversions and serial output), so its phase walks. VAL II's 28 ms cycle: a timer interrupt off its
  /// own crystal (+-50 ppm), each cycle starting up to a few tenths of a ms late (0.1 ms, not accumulating).
  sim::ClockSettings sensor_clock{100, 0.2e-3, true};
  sim::ClockSettings controller_clock{50, 0.1e-3, false};
};

/// The paper's cell: 28 ms controller, 16 ms sensor, unsynchronised random phases, 2 ms transport delay.
TimingSettings paper_timing();
/// The "well-behaved system" the paper contrasts with: everything synchronous at 1 ms, no delay, ideal clocks.
TimingSettings ideal_timing();
/// Today's force-controlled arms (docs/timing.md gives each number's source): a 1 ms external-control cycle
/// (Franka FCI, ABB EGM), a 1 kHz sensor stream (Net F/T, Franka's estimate) on its own clock, 1 ms transport.
TimingSettings modern_timing();
/// paper, ideal or modern.
std::optional<TimingSettings> timing_by_name(std::string_view name);
std::optional<Pace> pace_by_name(std::string_view name);
const char* to_string(Pace pace);

}  // namespace armmon::daemon
