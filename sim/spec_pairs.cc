// SPDX-License-Identifier: Apache-2.0
#include "sim/spec_pairs.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "sim/shape.h"  // ShapeError

namespace armmon::sim {

std::vector<std::pair<std::string, double>> read_spec_pairs(const std::string& part, const std::string& text,
                                                            const std::vector<std::string>& keys,
                                                            const std::string& form) {
  const auto fail = [&part](const std::string& what) { throw ShapeError(part + ": " + what); };
  std::string key_list;
  for (const std::string& k : keys) key_list += (key_list.empty() ? "" : ", ") + k;
  std::vector<std::pair<std::string, double>> pairs;
  std::size_t from = 0;
  while (from <= text.size()) {
    const std::size_t comma = std::min(text.find(',', from), text.size());
    const std::string item = text.substr(from, comma - from);
    from = comma + 1;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) fail("expected " + form + ", got '" + item + "'");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) fail("unknown key '" + key + "' (" + key_list + ")");
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v)) fail(key + ": expected a number, got '" + value + "'");
    pairs.emplace_back(key, v);
  }
  return pairs;
}

}  // namespace armmon::sim
