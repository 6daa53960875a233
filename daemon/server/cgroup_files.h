// SPDX-License-Identifier: Apache-2.0
// The few cgroup file operations the sandboxes' groups need (memory_budget.h, sandbox_cpu_group.h): finding this
// process's own cgroup of a controller (v1's hierarchy of that controller, or v2's unified one where the parent
// delegates the controller), creating a child group of it, and removing the groups of daemons killed before they
// could remove theirs.
#pragma once

#include <string>

namespace armmon::daemon::cgroup {

/// "" on success, else "PATH: why".
std::string write_file(const std::string& path, const std::string& text);

/// This process's cgroup directory for CONTROLLER ("memory", "cpu"), with v2 set when it is the unified
/// hierarchy's; "" and WHY when there is none this process could give children of that controller.
std::string own_group(const std::string& controller, bool& v2, std::string& why);

/// PARENT/armmon-sandboxes-PID, created after removing stale ones of dead daemons; "" and WHY on failure.
std::string make_sandbox_group(const std::string& parent, std::string& why);

/// Waits for the group's processes (the daemon's own children, killed) and removes it.
void remove_group(const std::string& dir);

}  // namespace armmon::daemon::cgroup
