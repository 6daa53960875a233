// SPDX-License-Identifier: Apache-2.0
// armmon bench: the simulation's real-time factor on this machine.
#pragma once

#include <string>
#include <vector>

#include "sim/push_replay.h"

namespace armmon::daemon {
int run_bench(const std::vector<std::string>& args);

/// The bench's push scene `scene` (round, triangle, ellipse or d; paper timing) under `backend`, `seconds` from
/// its first contact, recorded from the MCOMPLY push's start for a replay in another engine (sim/push_replay.h).
/// Throws std::invalid_argument for another scene, std::runtime_error if the approach fails.
sim::PushReplay record_push(const std::string& scene, sim::ContactBackend backend, double seconds, double physics_step);
}  // namespace armmon::daemon
