// SPDX-License-Identifier: Apache-2.0
// armmon servo-response: the arm's measured servo response and the tip's nominal stiffness over the workspace,
// as CSV files for docs/cell.md's figures (tools/servo_figures.sh draws them).
#pragma once

#include <string>
#include <vector>

namespace armmon::daemon {
int run_servo_response(const std::vector<std::string>& args);
}
