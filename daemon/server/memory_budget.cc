// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/memory_budget.h"

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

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

// "" on success, else why not.
std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (out) out << text;
  if (out) out.flush();
  if (!out) return path + ": " + std::strerror(errno);
  return "";
}

// The memory cgroup this process is in, as a directory, and whether it is v2; empty: none found.
std::string own_memory_cgroup(bool& v2) {
  std::ifstream in("/proc/self/cgroup");
  std::string line, v2_path;
  while (std::getline(in, line)) {
    // hierarchy-ID:controllers:path
    const auto a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    std::stringstream list(controllers);
    for (std::string c; std::getline(list, c, ',');) {
      if (c == "memory") {
        v2 = false;
        return "/sys/fs/cgroup/memory" + path;
      }
    }
    if (line.rfind("0::", 0) == 0) v2_path = path;
  }
  std::ifstream controllers("/sys/fs/cgroup/cgroup.controllers");
  std::string c;
  while (controllers >> c) {
    if (c == "memory" && !v2_path.empty()) {
      v2 = true;
      return "/sys/fs/cgroup" + (v2_path == "/" ? std::string() : v2_path);
    }
  }
  return "";
}

// v2: a child cgroup of parent gets a memory.max only if parent's subtree_control lists memory.
bool delegates_memory(const std::string& parent) {
  std::ifstream in(parent + "/cgroup.subtree_control");
  std::string c;
  while (in >> c) {
    if (c == "memory") return true;
  }
  return false;
}

// The cgroups of daemons that were killed before they could remove theirs: empty, their process gone.
void remove_stale(const std::string& parent) {
  DIR* d = opendir(parent.c_str());
  if (!d) return;
  const std::string prefix = "armmon-sandboxes-";
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      rmdir((parent + "/" + name).c_str());  // fails, harmlessly, while a process is still in it
    }
  }
  closedir(d);
}

}  // namespace

MemoryBudget::MemoryBudget(std::size_t budget_bytes)
    : budget_(budget_bytes != 0 ? budget_bytes : machine_ram() / 4 * 3) {
  bool v2 = false;
  const std::string parent = own_memory_cgroup(v2);
  std::string why = "no memory cgroup";
  if (!parent.empty() && v2 && !delegates_memory(parent)) {
    why = parent + " does not delegate the memory controller";
  } else if (!parent.empty()) {
    remove_stale(parent);
    const std::string dir = parent + "/armmon-sandboxes-" + std::to_string(getpid());
    if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
      why = dir + ": " + std::strerror(errno);
    } else {
      why = write_file(dir + (v2 ? "/memory.max" : "/memory.limit_in_bytes"), std::to_string(budget_));
      if (why.empty()) {
        cgroup_ = dir;
      } else {
        rmdir(dir.c_str());
      }
    }
  }
  wall_ = cgroup_.empty() ? "accounting only (" + why + ")" : std::string(v2 ? "cgroup v2 " : "cgroup v1 ") + cgroup_;
  // The daemon's own score: lowering it needs CAP_SYS_RESOURCE.
  const std::string daemon = write_file("/proc/self/oom_score_adj", "-500");
  wall_ += daemon.empty() ? "; oom_score_adj: daemon -500, sandboxes 1000"
                          : "; oom_score_adj: sandboxes 1000, daemon unchanged (lowering it was refused)";
}

MemoryBudget::~MemoryBudget() {
  if (cgroup_.empty()) return;
  // Sandboxes of sessions that closed as the daemon stopped may not have been reaped yet: they are our children,
  // already killed; wait for them so the cgroup is empty.
  std::ifstream procs(cgroup_ + "/cgroup.procs");
  for (pid_t pid = 0; procs >> pid;) {
    ::kill(pid, SIGKILL);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  rmdir(cgroup_.c_str());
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
  if (!cgroup_.empty()) write_file(cgroup_ + "/cgroup.procs", p);
  write_file("/proc/" + p + "/oom_score_adj", "1000");
}

}  // namespace armmon::daemon
