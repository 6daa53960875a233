// SPDX-License-Identifier: Apache-2.0
// armmon view TRACE.csv: the browser's view of a recorded trace (docs/view.md), served, or one still as a PNG
// through headless Chromium.
#pragma once

#include <string>
#include <vector>

namespace armmon::daemon {

/// `armmon view TRACE.csv [--port P] [--snapshot T --out FILE.png [--size WxH]]`. Returns the exit status.
int run_view(const std::vector<std::string>& args);
extern const char* kViewUsage;

}  // namespace armmon::daemon
