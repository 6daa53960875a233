// SPDX-License-Identifier: Apache-2.0
// A deliberate hole in the sandbox's allow-list, compiled only into the test build `armmon_escape_test` (never into
// armmon: tests/e2e/serve/test_wall.py checks): `(%test-escape WHAT [ARG])` bound in every session, making the
// calls an allow-list mistake would hand a client (`system`, `execve`, creating and renaming files, sockets,
// signals and ptrace to another process), and answering what the kernel said. Also threads and a collection,
// which must keep working under the wall, and the process's own view of it ("status").
#include <errno.h>
#include <fcntl.h>
#include <libguile.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/ptrace.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>

namespace armmon::daemon {
namespace {

std::string errno_name(int e) {
  const char* name = strerrorname_np(e);
  return name ? name : "errno " + std::to_string(e);
}

// "ok" when rc is not -1, else the errno's name.
std::string outcome(long rc) { return rc != -1 ? std::string("ok") : errno_name(errno); }

std::string text_of(SCM arg) {
  if (SCM_UNBNDP(arg) || !scm_is_string(arg)) return "";
  char* s = scm_to_utf8_string(arg);
  std::string out = s;
  std::free(s);
  return out;
}

void* thread_body(void* out) {
  *static_cast<int*>(out) = 42;
  return nullptr;
}

SCM guile_thread_body() { return scm_length(scm_make_list(scm_from_int(100000), SCM_BOOL_F)); }

std::string status() {
  // "pid=P uid=U gid=G groups=none nnp=1 seccomp=2 threads=N policy=SCHED_IDLE nproc=N": the first value of each
  // /proc/self/status field, its groups joined by commas.
  std::ifstream in("/proc/self/status");
  std::string line, out = "pid=" + std::to_string(getpid());
  const std::pair<const char*, const char*> keys[] = {{"Uid:", "uid"}, {"Gid:", "gid"}, {"Groups:", "groups"},
                                                      {"NoNewPrivs:", "nnp"}, {"Seccomp:", "seccomp"},
                                                      {"Threads:", "threads"}};
  while (std::getline(in, line)) {
    for (const auto& [key, name] : keys) {
      if (line.rfind(key, 0) != 0) continue;
      std::string values;
      std::size_t at = std::strlen(key);
      while (at < line.size()) {
        const std::size_t start = line.find_first_not_of(" \t", at);
        if (start == std::string::npos) break;
        const std::size_t end = std::min(line.find_first_of(" \t", start), line.size());
        if (!values.empty() && std::string(name) != "groups") break;  // the real id only
        values += (values.empty() ? "" : ",") + line.substr(start, end - start);
        at = end;
      }
      out += std::string(" ") + name + "=" + (values.empty() ? "none" : values);
    }
  }
  rlimit nproc{};
  getrlimit(RLIMIT_NPROC, &nproc);
  const int policy = sched_getscheduler(0);
  out += std::string(" policy=") + (policy == SCHED_IDLE ? "SCHED_IDLE" : std::to_string(policy));
  out += " nproc=" + (nproc.rlim_cur == RLIM_INFINITY ? std::string("unlimited") : std::to_string(nproc.rlim_cur));
  return out;
}

SCM test_escape(SCM what_scm, SCM arg) {
  const std::string what = text_of(what_scm);
  const std::string path = text_of(arg);
  std::string out;
  errno = 0;
  if (what == "system") {
    const int rc = std::system(("touch '" + path + "'").c_str());
    const int e = errno;
    out = rc == 0 ? "ok" : "status " + std::to_string(rc) + ", " + errno_name(e);
  } else if (what == "execve") {
    const std::string command = "touch '" + path + "'";
    char* argv[] = {const_cast<char*>("sh"), const_cast<char*>("-c"), const_cast<char*>(command.c_str()), nullptr};
    out = outcome(execve("/bin/sh", argv, environ));  // returns only when refused
  } else if (what == "fork") {
    const pid_t pid = fork();
    if (pid == 0) _exit(0);
    if (pid > 0) waitpid(pid, nullptr, 0);
    out = outcome(pid);
  } else if (what == "create") {
    const int fd = open(path.c_str(), O_CREAT | O_WRONLY | O_EXCL, 0600);
    out = outcome(fd);
    if (fd >= 0) close(fd);
  } else if (what == "open-write") {
    const int fd = open(path.c_str(), O_WRONLY);
    out = outcome(fd);
    if (fd >= 0) close(fd);
  } else if (what == "open-read") {
    const int fd = open(path.c_str(), O_RDONLY);
    out = outcome(fd);
    if (fd >= 0) close(fd);
  } else if (what == "rename") {
    out = outcome(rename(path.c_str(), (path + ".moved").c_str()));
  } else if (what == "unlink") {
    out = outcome(unlink(path.c_str()));
  } else if (what == "link") {
    out = outcome(link(path.c_str(), (path + ".link").c_str()));
  } else if (what == "mkdir") {
    out = outcome(mkdir(path.c_str(), 0700));
  } else if (what == "socket") {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    out = outcome(fd);
    if (fd >= 0) close(fd);
  } else if (what == "socketpair") {
    int fds[2];
    const int rc = socketpair(AF_UNIX, SOCK_STREAM, 0, fds);
    out = outcome(rc);
    if (rc == 0) close(fds[0]), close(fds[1]);
  } else if (what == "kill" || what == "ptrace") {
    const pid_t pid = scm_is_integer(arg) ? scm_to_int(arg) : 0;
    if (what == "kill") {
      out = outcome(kill(pid, 0));  // signal 0: only whether it may be signalled
    } else {
      const long rc = ptrace(PTRACE_ATTACH, pid, nullptr, nullptr);
      out = outcome(rc);
      if (rc == 0) ptrace(PTRACE_DETACH, pid, nullptr, nullptr);
    }
  } else if (what == "thread") {
    // A plain POSIX thread, then a Guile thread (call-with-new-thread), each joined.
    pthread_t thread;
    int value = 0;
    const int rc = pthread_create(&thread, nullptr, thread_body, &value);
    if (rc != 0) {
      out = "pthread_create: " + errno_name(rc);
    } else {
      pthread_join(thread, nullptr);
      SCM thunk = scm_c_make_gsubr("guile-thread-body", 0, 0, 0, reinterpret_cast<scm_t_subr>(guile_thread_body));
      SCM t = scm_call_1(scm_c_public_ref("ice-9 threads", "call-with-new-thread"), thunk);
      SCM result = scm_call_1(scm_c_public_ref("ice-9 threads", "join-thread"), t);
      out = value == 42 && scm_is_eq(result, scm_from_int(100000)) ? "ok" : "wrong thread results";
    }
  } else if (what == "gc") {
    scm_gc();
    out = "ok";
  } else if (what == "status") {
    out = status();
  } else {
    out = "unknown attempt";
  }
  return scm_from_utf8_string(out.c_str());
}

}  // namespace

void install_test_escape(SCM module) {
  SCM proc = scm_c_make_gsubr("%test-escape", 1, 1, 0, reinterpret_cast<scm_t_subr>(test_escape));
  scm_c_module_define(module, "%test-escape", proc);
}

}  // namespace armmon::daemon
