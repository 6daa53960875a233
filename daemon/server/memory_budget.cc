// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/memory_budget.h"

#include <unistd.h>

#include <fstream>

#include "daemon/server/cgroup_files.h"

namespace armmon::daemon {
namespace {

std::size_t machine_ram() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::size_t kib = 0;
  while (in >> key >> kib) {
    if (key == "MemTotal:") return kib << 10;
    in.ignore(256, '\n');
  }
  return std::size_t{4} << 30;  // unknown: assume a small machine
}

}  // namespace

MemoryBudget::MemoryBudget(std::size_t budget_bytes)
    : budget_(budget_bytes != 0 ? budget_bytes : machine_ram() / 4 * 3) {
  bool v2 = false;
  std::string why;
  const std::string parent = cgroup::own_group("memory", v2, why);
  if (!parent.empty()) {
    const std::string dir = cgroup::make_sandbox_group(parent, why);
    if (!dir.empty()) {
      why = cgroup::write_file(dir + (v2 ? "/memory.max" : "/memory.limit_in_bytes"), std::to_string(budget_));
      if (why.empty()) {
        cgroup_ = dir;
      } else {
        rmdir(dir.c_str());
      }
    }
  }
  wall_ = cgroup_.empty() ? "accounting only (" + why + ")" : std::string(v2 ? "cgroup v2 " : "cgroup v1 ") + cgroup_;
  // The daemon's own score: lowering it needs CAP_SYS_RESOURCE.
  const std::string daemon = cgroup::write_file("/proc/self/oom_score_adj", "-500");
  wall_ += daemon.empty() ? "; oom_score_adj: daemon -500, sandboxes 1000"
                          : "; oom_score_adj: sandboxes 1000, daemon unchanged (lowering it was refused)";
}

MemoryBudget::~MemoryBudget() {
  if (!cgroup_.empty()) cgroup::remove_group(cgroup_);
}

bool MemoryBudget::reserve(std::size_t bytes) {
  if (reserved_ + bytes > budget_) return false;
  reserved_ += bytes;
  ++live_;
  return true;
}

void MemoryBudget::release(std::size_t bytes) {
  reserved_ -= bytes < reserved_ ? bytes : reserved_;
  if (live_ > 0) --live_;
}

void MemoryBudget::adopt(pid_t pid) const {
  const std::string p = std::to_string(pid);
  if (!cgroup_.empty()) cgroup::write_file(cgroup_ + "/cgroup.procs", p);
  cgroup::write_file("/proc/" + p + "/oom_score_adj", "1000");
}

}  // namespace armmon::daemon
