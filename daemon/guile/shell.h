// SPDX-License-Identifier: Apache-2.0
// The armmon shell: embedded Guile with the cell loaded, as a REPL, a script runner or a one-shot evaluator.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "daemon/control/control_loop.h"

namespace armmon::daemon {

struct ShellOptions {
  RobotSettings robot;
  std::string trace_file;  ///< empty: no trace
  bool pace_given = false;  ///< --pace was on the command line (the REPL and the daemon default to realtime)
  bool quiet = false;       ///< --quiet: no live status line during motions in the REPL
  int view_port = -1;       ///< --view PORT: the browser's view (docs/view.md); -1: none
  /// Called on the Guile thread once the control loop exists; what it returns lives until just before the loop
  /// goes. How the command line attaches the browser's view (daemon/view, which guile does not know). It may
  /// throw std::exception: the message is printed and the job ends with status 1.
  std::function<std::shared_ptr<void>(ControlLoop&)> attach;
};

/// Each returns the process exit status: 0 on success, 1 on an error (message on stderr).
int run_repl(const ShellOptions& options);
int run_script(const ShellOptions& options, const std::string& file, const std::vector<std::string>& args);
int run_eval(const ShellOptions& options, const std::string& expression);

/// Sets up Guile for armmon in the calling (Guile) thread: the primitives, the load path, (armmon core).
void initialise_scheme();

/// Where armmon's Scheme modules live: $ARMMON_SCHEME_DIR if set and not empty, else the source tree's scheme/.
std::string scheme_directory();
/// Where the modules' bytecode lives: $ARMMON_SCHEME_COMPILED_DIR if set (empty: none), none when
/// $ARMMON_SCHEME_DIR chose other sources, else the build's scheme-compiled/.
std::string scheme_compiled_directory();
/// Puts scheme_directory() first in Guile's %load-path and scheme_compiled_directory() first in its
/// %load-compiled-path (the shell's and every sandbox process's one place).
void add_scheme_load_path();

}  // namespace armmon::daemon
