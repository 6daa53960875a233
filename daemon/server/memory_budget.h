// SPDX-License-Identifier: Apache-2.0
// The memory budget of all sandboxes together (docs/protocol.md, "Security"): each live sandbox reserves its
// address-space limit (--client-mib) from --sandbox-budget-mib, and one that would not fit is not started, so the
// sandboxes together can never map more than the budget. Where the machine offers a writable memory cgroup (v1's
// memory controller or v2's memory.max), the sandboxes also run in a cgroup of their own limited to the budget: a
// wall on what they really use, kernel memory included. Each sandbox gets oom_score_adj 1000 (the kernel's OOM
// killer takes a sandbox first); the daemon asks for a low one, which needs CAP_SYS_RESOURCE.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>

namespace armmon::daemon {

class MemoryBudget {
 public:
  /// budget_bytes: 0 for 3/4 of the machine's RAM. Sets up the cgroup where it can, and the daemon's OOM score.
  explicit MemoryBudget(std::size_t budget_bytes);
  ~MemoryBudget();  ///< removes the cgroup (its processes have ended by then)
  MemoryBudget(const MemoryBudget&) = delete;
  MemoryBudget& operator=(const MemoryBudget&) = delete;

  /// A sandbox of bytes is about to start: false when it would not fit.
  bool reserve(std::size_t bytes);
  void release(std::size_t bytes);
  /// A started sandbox: into the cgroup, OOM score 1000.
  void adopt(pid_t pid) const;

  std::size_t budget() const { return budget_; }
  std::size_t reserved() const { return reserved_; }
  int live() const { return live_; }
  /// "cgroup v1 PATH" / "accounting only (...)" and the OOM scores: for server-stats.
  const std::string& wall() const { return wall_; }

 private:
  std::size_t budget_;
  std::size_t reserved_ = 0;
  int live_ = 0;
  std::string cgroup_;  // the sandboxes' cgroup directory; empty: none
  std::string wall_;
};

}  // namespace armmon::daemon
