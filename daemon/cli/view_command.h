// SPDX-License-Identifier: Apache-2.0
// armmon view TRACE.csv: the browser's view of a recorded trace (docs/view.md), served, or one still as a PNG
// through headless Chromium.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace armmon::daemon {

class ControlLoop;

/// `armmon view TRACE.csv [--port P] [--snapshot T --out FILE.png [--size WxH]]`. Returns the exit status.
int run_view(const std::vector<std::string>& args);
extern const char* kViewUsage;

/// For `armmon repl --view PORT` and `armmon run --view PORT` (ShellOptions::attach): the live view of the loop
/// on 127.0.0.1:PORT, with the ground truth (the local shell's user has (armmon truth) anyway); the address on
/// stderr. What it returns stops the view and takes its observer off the loop.
std::function<std::shared_ptr<void>(ControlLoop&)> live_view(int port);

}  // namespace armmon::daemon
