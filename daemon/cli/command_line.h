// SPDX-License-Identifier: Apache-2.0
// What every subcommand's option parsing shares (GNU style): `--opt=value` as `--opt value`, the nearest known
// option for a misspelt one, and the one format of a usage error:
//   armmon COMMAND: what went wrong (armmon COMMAND --help)      exit status 2
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace armmon::daemon {

/// args with every `--opt=value` before the first positional argument split into `--opt` `value`. Options in
/// takes_value consume the next argument (so it is not taken for a positional); with stop_at_positional the
/// arguments from the first positional on are left as they are (a script's own).
std::vector<std::string> split_option_values(const std::vector<std::string>& args,
                                             const std::vector<std::string>& takes_value, bool stop_at_positional);

/// "; did you mean --X?" for the known option nearest to `option` by edit distance, or "".
std::string did_you_mean(const std::string& option, const std::vector<std::string>& known);

/// Prints "armmon COMMAND: MESSAGE (armmon COMMAND --help)" on stderr and returns 2.
int usage_error(const std::string& command, const std::string& message);

/// A command line that cannot be run: MESSAGE is the whole line ("--seed: expected ..."). exit_status 2: the
/// command line itself is wrong; 1: a value in it is (a bad shape, a negative clearance).
struct UsageError {
  std::string message;
  int exit_status = 2;
};

/// TEXT as a finite number; else throws UsageError "OPTION: expected a number, got 'TEXT'".
double number_value(const std::string& option, const std::string& text);

/// An MM,DEG option's value ("6.35,5": both finite and non-negative) as its two texts, kept as written so a
/// campaign can hand them on to its children verbatim; else throws UsageError.
std::pair<std::string, std::string> mm_deg_value(const std::string& option, const std::string& text);

/// The program's version, as CMake's project() says it.
const char* armmon_version();

}  // namespace armmon::daemon
