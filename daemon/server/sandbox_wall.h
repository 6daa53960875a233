// SPDX-License-Identifier: Apache-2.0
// The second wall of a sandbox process (docs/protocol.md, "Second wall: seccomp, no_new_privs, user, NPROC"):
// behind the Guile allow-list, what the kernel itself refuses the process, so that one mistake in the allow-list
// (a binding that reaches `system`, a file port, the FFI) does not hand over the daemon's user. In the order the
// worker applies them:
//
//   1. before Guile starts (forbid_new_privileges): no_new_privs;
//   2. after Guile has started (at nice 15, one of at most --sandbox-starts at once) and loaded the session's
//      modules, and before it evaluates any client code: the unprivileged sandbox user when the daemon runs as root
//      (become_sandbox_user: its groups dropped, RLIMIT_NPROC), SCHED_IDLE for every thread (lower_to_idle), then
//      (install_seccomp_wall) a seccomp filter, on every thread, that answers EPERM to process creation and
//      execution, new sockets, creating, writing, renaming, linking and deleting files, signals and ptrace to
//      other processes, and the calls that change the system or the process's identity.
//
// The user changes after Guile's start, not before: Guile reads the Scheme files as the daemon's user, so they
// need not be readable by the sandbox user (a checkout under /root, as in CI); no client code has run by then.
// Each returns "" or a one-line reason; the worker does not serve without its wall.
#pragma once

#include <sys/types.h>

#include <string>

namespace armmon::daemon {

/// Who a sandbox process becomes: the daemon resolves --sandbox-user once, at its start, when it runs as root.
struct SandboxIdentity {
  bool drop = false;  ///< switch to uid/gid (the daemon is root); else the process keeps the daemon's user
  uid_t uid = 0;
  gid_t gid = 0;
  long nproc_headroom = 0;  ///< RLIMIT_NPROC: the user's tasks at the start plus this many (threads count)
};

/// The sandbox user's identity for the daemon: name's uid and gid when the daemon runs as root, or nothing to do
/// when it does not. Throws std::runtime_error with a one-line reason: an unknown user, or root (or group root).
SandboxIdentity resolve_sandbox_user(const std::string& name, int max_clients);

/// Step 1, before Guile starts and before any thread exists: no_new_privs.
std::string forbid_new_privileges();

/// Step 2a: the sandbox user (every supplementary group dropped; real, effective and saved ids), checked not to
/// get root back, and RLIMIT_NPROC; nothing when identity.drop is false.
std::string become_sandbox_user(const SandboxIdentity& identity);

/// Step 2b: every thread of the process to SCHED_IDLE. Any thread of normal or real-time priority then runs
/// first, whatever the nice values, and wakes at once when a sandbox holds the CPU. A process may always lower
/// itself to it. The start (Guile's boot, ~0.3 s of CPU) stays at nice 15: capped by the daemon, it does not
/// wait behind every busy sandbox.
std::string lower_to_idle();

/// Step 2c, last before client code: the seccomp filter, synchronised to every thread.
std::string install_seccomp_wall();

}  // namespace armmon::daemon
