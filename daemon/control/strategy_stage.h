// SPDX-License-Identifier: Apache-2.0
// The stage a strategy says it is in (`set-stage!`: approach, orient-1, insert, search, ...), for the view's
// status line and the trace's `# stage` lines. A short name in a fixed array, so the control thread copies it
// without allocating, and a count of its changes (the view asks for the name only when the count moves).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace armmon::daemon {

struct StrategyStage {
  static constexpr std::size_t kMaxLength = 31;
  std::array<char, kMaxLength + 1> name{};  ///< NUL-terminated; "" when no strategy stage is set
  std::uint64_t changes = 0;                ///< how many times set() was called

  std::string_view view() const noexcept { return std::string_view(name.data()); }
  /// Sets the name (cut at kMaxLength characters) and counts the change. Allocation-free.
  void set(std::string_view stage) noexcept {
    const std::size_t n = stage.size() < kMaxLength ? stage.size() : kMaxLength;
    for (std::size_t i = 0; i < n; ++i) name[i] = stage[i];
    name[n] = '\0';
    ++changes;
  }
};

/// "" when `stage` is a valid stage name (1 to 31 of letters, digits, '-', '_', '.', '/'), else why not.
inline const char* stage_name_error(std::string_view stage) noexcept {
  if (stage.empty() || stage.size() > StrategyStage::kMaxLength) return "a stage name has 1 to 31 characters";
  for (const char c : stage) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                    c == '_' || c == '.' || c == '/';
    if (!ok) return "a stage name has only letters, digits and - _ . /";
  }
  return "";
}

}  // namespace armmon::daemon
