// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/sandbox_cpu_group.h"

#include <unistd.h>

#include "daemon/server/cgroup_files.h"

namespace armmon::daemon {

SandboxCpuGroup::SandboxCpuGroup() {
  bool v2 = false;
  std::string why;
  const std::string parent = cgroup::own_group("cpu", v2, why);
  std::string dir = parent.empty() ? std::string() : cgroup::make_sandbox_group(parent, why);
  if (!dir.empty()) {
    const char* weight_file = v2 ? "/cpu.weight" : "/cpu.shares";
    const char* weight = v2 ? "1" : "2";  // each version's least
    why = cgroup::write_file(dir + weight_file, weight);
    if (!why.empty()) {
      rmdir(dir.c_str());
      dir.clear();
    }
  }
  if (dir.empty()) {
    description_ = "none (" + why + ")";
    return;
  }
  dir_ = dir;
  description_ = std::string(v2 ? "cgroup v2 " : "cgroup v1 ") + dir_ + " (" + (v2 ? "cpu.weight 1" : "cpu.shares 2");
  // cpu.idle (Linux 5.15): the group as a whole is scheduled as SCHED_IDLE against its siblings.
  if (access((dir_ + "/cpu.idle").c_str(), F_OK) == 0) {
    description_ += cgroup::write_file(dir_ + "/cpu.idle", "1").empty() ? ", cpu.idle 1" : ", cpu.idle refused";
  }
  description_ += ")";
}

SandboxCpuGroup::~SandboxCpuGroup() {
  if (!dir_.empty()) cgroup::remove_group(dir_);
}

void SandboxCpuGroup::adopt(pid_t pid) const {
  if (!dir_.empty()) cgroup::write_file(dir_ + "/cgroup.procs", std::to_string(pid));
}

}  // namespace armmon::daemon
