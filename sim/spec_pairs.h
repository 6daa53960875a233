// SPDX-License-Identifier: Apache-2.0
// A part's spec on the command line, `key=value,...` (the bayonet's, the thread's): read once here so that every
// part says the same of a bad pair. Not for the control cycle (it allocates).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace armmon::sim {

// The pairs of TEXT in order, each key one of KEYS and each value a finite number (in the spec's units). A bad
// pair throws ShapeError("PART: ..."): "expected FORM, got 'item'", "unknown key 'k' (KEYS)" or "k: expected a
// number, got 'v'".
std::vector<std::pair<std::string, double>> read_spec_pairs(const std::string& part, const std::string& text,
                                                            const std::vector<std::string>& keys,
                                                            const std::string& form = "key=value");

}  // namespace armmon::sim
