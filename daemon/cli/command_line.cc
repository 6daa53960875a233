// SPDX-License-Identifier: Apache-2.0
#include "daemon/cli/command_line.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>

namespace armmon::daemon {

std::vector<std::string> split_option_values(const std::vector<std::string>& args,
                                             const std::vector<std::string>& takes_value, bool stop_at_positional) {
  std::vector<std::string> out;
  bool positional_seen = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (positional_seen && stop_at_positional) {
      out.push_back(a);
      continue;
    }
    const auto eq = a.find('=');
    if (a.rfind("--", 0) == 0 && eq != std::string::npos && eq > 2) {
      out.push_back(a.substr(0, eq));
      out.push_back(a.substr(eq + 1));
      continue;
    }
    out.push_back(a);
    if (std::find(takes_value.begin(), takes_value.end(), a) != takes_value.end()) {
      if (i + 1 < args.size()) out.push_back(args[++i]);
    } else if (a.empty() || a[0] != '-' || a == "-") {
      positional_seen = true;
    }
  }
  return out;
}

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({above + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}
}  // namespace

double number_value(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) {
    throw UsageError{option + ": expected a number, got '" + text + "'"};
  }
  return v;
}

std::pair<std::string, std::string> mm_deg_value(const std::string& option, const std::string& text) {
  const auto comma = text.find(',');
  if (comma == std::string::npos) throw UsageError{option + ": expected MM,DEG, e.g. 6.35,5"};
  std::pair<std::string, std::string> parts{text.substr(0, comma), text.substr(comma + 1)};
  if (number_value(option, parts.first) < 0 || number_value(option, parts.second) < 0) {
    throw UsageError{option + ": must not be negative"};
  }
  return parts;
}

std::string did_you_mean(const std::string& option, const std::vector<std::string>& known) {
  const std::string name = option.substr(0, option.find('='));
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(3, name.size() / 3) + 1;  // at most 3 edits, or a third
  for (const std::string& k : known) {
    const std::size_t d = edit_distance(name, k);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return best.empty() ? std::string() : "; did you mean " + best + "?";
}

int usage_error(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "armmon %s: %s (armmon %s --help)\n", command.c_str(), message.c_str(), command.c_str());
  return 2;
}

const char* armmon_version() { return ARMMON_VERSION; }

}  // namespace armmon::daemon
