// SPDX-License-Identifier: Apache-2.0
// armmon fidelity: Whitney's quasi-static peg-in-hole sweeps on the bare compliant-peg rig (docs/fidelity.md).
#pragma once

#include <string>
#include <vector>

namespace armmon::daemon {
extern const char* kFidelityUsage;
int run_fidelity(const std::vector<std::string>& args);
}  // namespace armmon::daemon
