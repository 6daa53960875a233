// SPDX-License-Identifier: Apache-2.0
// The sandboxes' CPU group (docs/protocol.md, "The control cycle first"): where the machine offers a writable cpu
// cgroup (v1's cpu controller, or v2's where the parent delegates it), every sandbox process runs in a group of
// its own with the smallest weight (v1 cpu.shares 2, v2 cpu.weight 1) and, where the kernel has it, cpu.idle 1:
// together the sandboxes weigh no more than one idle task against the daemon's threads and the machine's other
// work, however many clients there are. Besides each thread's own SCHED_IDLE (sandbox_wall.h), this holds for a
// thread the sandbox might start past it.
#pragma once

#include <sys/types.h>

#include <string>

namespace armmon::daemon {

class SandboxCpuGroup {
 public:
  SandboxCpuGroup();   ///< sets the group up where it can
  ~SandboxCpuGroup();  ///< removes it
  SandboxCpuGroup(const SandboxCpuGroup&) = delete;
  SandboxCpuGroup& operator=(const SandboxCpuGroup&) = delete;

  /// A started sandbox: into the group (nothing where there is none).
  void adopt(pid_t pid) const;
  /// "cgroup v1 PATH (cpu.shares 2, cpu.idle 1)" or "none (why)": for server-stats.
  const std::string& describe() const { return description_; }
  /// The group's directory; empty: none.
  const std::string& directory() const { return dir_; }

 private:
  std::string dir_;
  std::string description_;
};

}  // namespace armmon::daemon
