// SPDX-License-Identifier: Apache-2.0
#include "daemon/control/timing.h"

namespace armmon::daemon {

TimingSettings paper_timing() { return TimingSettings{}; }

TimingSettings ideal_timing() {
  TimingSettings t;
  t.name = "ideal";
  t.physics_step = 0.001;
  t.alter_period = 0.001;
  t.random_alter_phase = false;
  t.sensor_period = 0.001;
  t.random_sensor_phase = false;
  t.sensor_delay = 0;
  t.sensor_clock = sim::ClockSettings{};
  t.controller_clock = sim::ClockSettings{};
  return t;
}

TimingSettings modern_timing() {
  TimingSettings t;
  t.name = "modern";
  t.physics_step = 0.001;
  t.alter_period = 0.001;       // Franka FCI and ABB EGM: 1 kHz external control (UR RTDE: 500 Hz, 2 ms)
  t.random_alter_phase = true;  // the controller's clock is its own; at one step per cycle the phase is 0
  t.sensor_period = 0.001;      // a 1 kHz stream (Net F/T's RDT runs to 7 kHz, filtered inside the sensor)
  t.random_sensor_phase = true;
  t.sensor_delay = 0.001;       // one cycle of Ethernet/UDP transport
  // The sensor streams on its own crystal with a streaming sensor's jitter (tens of us, not the paper-era 0.2 ms;
  // under a tenth of the 1 ms period, sim/sensor_clock.h). The 1 kHz external loop is clocked by the robot's own
  // controller, as FCI's and EGM's are, so it keeps step with the servo: no drift of its own against the arm.
  t.sensor_clock = sim::ClockSettings{50, 10e-6, true};
  t.controller_clock = sim::ClockSettings{};
  return t;
}

std::optional<TimingSettings> timing_by_name(std::string_view name) {
  if (name == "paper") return paper_timing();
  if (name == "ideal") return ideal_timing();
  if (name == "modern") return modern_timing();
  return std::nullopt;
}

std::optional<Pace> pace_by_name(std::string_view name) {
  if (name == "fast") return Pace::fast;
  if (name == "realtime") return Pace::realtime;
  return std::nullopt;
}

const char* to_string(Pace pace) { return pace == Pace::fast ? "fast" : "realtime"; }

}  // namespace armmon::daemon
