// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/sandbox_wall.h"

#include <dirent.h>
#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <sched.h>
#include <seccomp.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace armmon::daemon {
namespace {

// Tasks (threads count, as RLIMIT_NPROC counts them) whose real uid is uid, from /proc.
long tasks_of(uid_t uid) {
  long tasks = 0;
  DIR* proc = opendir("/proc");
  if (!proc) return 0;
  while (const dirent* e = readdir(proc)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const std::string path = std::string("/proc/") + e->d_name + "/status";
    std::FILE* f = std::fopen(path.c_str(), "r");
    if (!f) continue;
    char line[256];
    long real = -1, threads = 0;
    while (std::fgets(line, sizeof line, f)) {
      if (std::strncmp(line, "Uid:", 4) == 0) real = std::strtol(line + 4, nullptr, 10);
      if (std::strncmp(line, "Threads:", 8) == 0) threads = std::strtol(line + 8, nullptr, 10);
    }
    std::fclose(f);
    if (real == static_cast<long>(uid)) tasks += threads;
  }
  closedir(proc);
  return tasks;
}

std::string failed(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

}  // namespace

SandboxIdentity resolve_sandbox_user(const std::string& name, int max_clients) {
  SandboxIdentity identity;
  if (geteuid() != 0) return identity;  // the sandboxes share the daemon's user, who is not root
  const passwd* user = getpwnam(name.c_str());
  if (!user) throw std::runtime_error("--sandbox-user " + name + ": no such user (the daemon runs as root, so its "
                                      "sandboxes run as an unprivileged user)");
  if (user->pw_uid == 0 || user->pw_gid == 0) {
    throw std::runtime_error("--sandbox-user " + name + ": is root or in group root; the sandboxes must not be");
  }
  identity.drop = true;
  identity.uid = user->pw_uid;
  identity.gid = user->pw_gid;
  // Each sandbox runs a main thread, Guile's signal and finalizer threads and one collector thread (GC_MARKERS=1):
  // 8 a client leaves room, and the sandbox user's other processes are counted at each start.
  identity.nproc_headroom = 8L * (max_clients + 8);
  return identity;
}

std::string forbid_new_privileges() {
  // Nothing this process executes can gain privileges (set-user-ID files, file capabilities); also what lets an
  // unprivileged process install a seccomp filter. Every thread started later inherits it.
  if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0) return failed("prctl(PR_SET_NO_NEW_PRIVS)");
  return "";
}

std::string become_sandbox_user(const SandboxIdentity& identity) {
  if (identity.drop) {
    // glibc applies each of these to every thread of the process.
    if (setgroups(0, nullptr) != 0) return failed("setgroups");
    if (setresgid(identity.gid, identity.gid, identity.gid) != 0) return failed("setresgid");
    if (setresuid(identity.uid, identity.uid, identity.uid) != 0) return failed("setresuid");
    if (getuid() == 0 || geteuid() == 0 || setuid(0) == 0) return "the sandbox user is still root";
    // RLIMIT_NPROC counts every task of the user: a bound on what a fork bomb could reach (the filter refuses
    // new processes anyway), with room for every client's threads. Only with a user of the sandboxes' own: the
    // daemon's user, when it is not root, runs other processes that count against it.
    const rlim_t nproc = static_cast<rlim_t>(tasks_of(identity.uid) + identity.nproc_headroom);
    const rlimit r{nproc, nproc};
    if (setrlimit(RLIMIT_NPROC, &r) != 0) return failed("setrlimit(RLIMIT_NPROC)");
  }
  return "";
}

std::string lower_to_idle() {
  // Every thread Guile has started so far (its collector's, its signal thread's if any); later ones inherit it.
  DIR* tasks = opendir("/proc/self/task");
  if (!tasks) return failed("/proc/self/task");
  std::string why;
  while (const dirent* e = readdir(tasks)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const sched_param none{};
    if (sched_setscheduler(static_cast<pid_t>(std::atoi(e->d_name)), SCHED_IDLE, &none) != 0 && errno != ESRCH) {
      why = failed("sched_setscheduler(SCHED_IDLE)");
    }
  }
  closedir(tasks);
  return why;
}

std::string install_seccomp_wall() {
  scmp_filter_ctx filter = seccomp_init(SCMP_ACT_ALLOW);
  if (!filter) return "seccomp_init failed";
  int error = 0;
  // On every thread (the collector's already run), and no_new_privs kept.
  error |= seccomp_attr_set(filter, SCMP_FLTATR_CTL_TSYNC, 1);
  error |= seccomp_attr_set(filter, SCMP_FLTATR_CTL_NNP, 1);
  const std::uint32_t deny = SCMP_ACT_ERRNO(EPERM);
  // Refused whatever their arguments. A name this libseccomp or architecture does not know is skipped.
  static const char* const kDenied[] = {
      // running programs, new processes (threads are allowed: clone with CLONE_THREAD, below)
      "execve", "execveat", "fork", "vfork",
      // new sockets: the channel to the daemon is already open
      "socket", "socketpair", "connect", "bind", "listen", "accept", "accept4",
      // creating, renaming, linking, deleting files and changing their metadata
      "creat", "rename", "renameat", "renameat2", "link", "linkat", "symlink", "symlinkat", "unlink", "unlinkat",
      "mkdir", "mkdirat", "rmdir", "mknod", "mknodat", "truncate", "chmod", "fchmod", "fchmodat", "chown", "fchown",
      "lchown", "fchownat", "utime", "utimes", "utimensat", "futimesat", "setxattr", "lsetxattr", "fsetxattr",
      "removexattr", "lremovexattr", "fremovexattr", "memfd_create", "name_to_handle_at", "open_by_handle_at",
      // other processes: signals (kill and tgkill to this process are allowed, below), tracing, their memory
      "tkill", "ptrace", "process_vm_readv", "process_vm_writev", "kcmp", "pidfd_open", "pidfd_getfd",
      "pidfd_send_signal",
      // the process's identity, namespaces, and calls that bypass this filter's view (io_uring's operations)
      "setuid", "setgid", "setreuid", "setregid", "setresuid", "setresgid", "setfsuid", "setfsgid", "setgroups",
      "capset", "unshare", "setns", "personality", "io_uring_setup", "io_uring_enter", "io_uring_register",
      "userfaultfd", "bpf", "perf_event_open", "keyctl", "add_key", "request_key", "fanotify_init",
      // the system's: mounts, modules, clocks, names, reboot, swap, raw I/O
      "mount", "umount2", "pivot_root", "chroot", "fsopen", "fsmount", "fsconfig", "fspick", "move_mount",
      "open_tree", "mount_setattr", "init_module", "finit_module", "delete_module", "kexec_load", "kexec_file_load",
      "reboot", "swapon", "swapoff", "acct", "quotactl", "settimeofday", "clock_settime", "adjtimex",
      "clock_adjtime", "sethostname", "setdomainname", "iopl", "ioperm", "modify_ldt", "syslog", "vhangup",
      "lookup_dcookie"};
  for (const char* name : kDenied) {
    const int nr = seccomp_syscall_resolve_name(name);
    if (nr == __NR_SCMP_ERROR || nr < 0) continue;
    error |= seccomp_rule_add(filter, deny, nr, 0);
  }
  // clone3 passes its flags in memory the filter cannot read: ENOSYS makes glibc fall back to clone, whose flags
  // it can (pthread_create, posix_spawn and system all go through that fallback).
  error |= seccomp_rule_add(filter, SCMP_ACT_ERRNO(ENOSYS), SCMP_SYS(clone3), 0);
  error |= seccomp_rule_add(filter, deny, SCMP_SYS(clone), 1, SCMP_A0(SCMP_CMP_MASKED_EQ, CLONE_THREAD, 0));
  // Opening for reading only: Guile loads modules on demand. Writing, creating or truncating: refused (RLIMIT_FSIZE
  // 0 stops writing contents, not creating files). openat2's flags are in memory: ENOSYS, glibc's open does not use it.
  for (const auto& [nr, flags_arg] : {std::pair<int, unsigned>{SCMP_SYS(open), 1}, {SCMP_SYS(openat), 2}}) {
    for (const scmp_datum_t mode : {O_WRONLY, O_RDWR, O_WRONLY | O_RDWR}) {
      error |= seccomp_rule_add(filter, deny, nr, 1, SCMP_CMP(flags_arg, SCMP_CMP_MASKED_EQ, O_ACCMODE, mode));
    }
    for (const scmp_datum_t bit : {O_CREAT, O_TRUNC}) {
      error |= seccomp_rule_add(filter, deny, nr, 1, SCMP_CMP(flags_arg, SCMP_CMP_MASKED_EQ, bit, bit));
    }
  }
  error |= seccomp_rule_add(filter, SCMP_ACT_ERRNO(ENOSYS), SCMP_SYS(openat2), 0);
  // Signals to this process only (the collector stops its threads with tgkill; abort() raises with it).
  const auto self = static_cast<scmp_datum_t>(getpid());
  for (const int nr : {SCMP_SYS(kill), SCMP_SYS(tgkill), SCMP_SYS(rt_sigqueueinfo), SCMP_SYS(rt_tgsigqueueinfo)}) {
    error |= seccomp_rule_add(filter, deny, nr, 1, SCMP_A0(SCMP_CMP_NE, self));
  }
  if (error != 0) {
    seccomp_release(filter);
    return "the seccomp filter could not be built";
  }
  const int loaded = seccomp_load(filter);
  seccomp_release(filter);
  if (loaded != 0) return std::string("seccomp_load: ") + std::strerror(-loaded);
  return "";
}

}  // namespace armmon::daemon
