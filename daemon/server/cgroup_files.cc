// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/cgroup_files.h"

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

namespace armmon::daemon::cgroup {
namespace {

// v2: a child cgroup of parent gets the controller's files only if parent's subtree_control lists it.
bool delegates(const std::string& parent, const std::string& controller) {
  std::ifstream in(parent + "/cgroup.subtree_control");
  std::string c;
  while (in >> c) {
    if (c == controller) return true;
  }
  return false;
}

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

std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (out) out << text;
  if (out) out.flush();
  if (!out) return path + ": " + std::strerror(errno);
  return "";
}

std::string own_group(const std::string& controller, bool& v2, std::string& why) {
  std::ifstream in("/proc/self/cgroup");
  std::string line, v2_path;
  while (std::getline(in, line)) {
    // hierarchy-ID:controllers:path
    const auto a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    std::stringstream list(controllers);
    for (std::string c; std::getline(list, c, ',');) {
      if (c == controller) {
        v2 = false;
        return "/sys/fs/cgroup/" + controller + (path == "/" ? std::string() : path);
      }
    }
    if (line.rfind("0::", 0) == 0) v2_path = path;
  }
  std::ifstream controllers("/sys/fs/cgroup/cgroup.controllers");
  for (std::string c; controllers >> c;) {
    if (c != controller || v2_path.empty()) continue;
    v2 = true;
    const std::string dir = "/sys/fs/cgroup" + (v2_path == "/" ? std::string() : v2_path);
    if (delegates(dir, controller)) return dir;
    why = dir + " does not delegate the " + controller + " controller";
    return "";
  }
  why = "no " + controller + " cgroup";
  return "";
}

std::string make_sandbox_group(const std::string& parent, std::string& why) {
  remove_stale(parent);
  const std::string dir = parent + "/armmon-sandboxes-" + std::to_string(getpid());
  if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    why = dir + ": " + std::strerror(errno);
    return "";
  }
  return dir;
}

void remove_group(const std::string& dir) {
  // Sandboxes of sessions that closed as the daemon stopped may not have been reaped yet: they are our children,
  // already killed; wait for them so the group is empty.
  std::ifstream procs(dir + "/cgroup.procs");
  for (pid_t pid = 0; procs >> pid;) {
    ::kill(pid, SIGKILL);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  rmdir(dir.c_str());
}

}  // namespace armmon::daemon::cgroup
