// SPDX-License-Identifier: Apache-2.0
// The second wall of a sandbox process (docs/protocol.md, "Second wall: seccomp, no_new_privs, user, NPROC"):
// behind the Guile allow-list, what the kernel itself refuses the process, so that one mistake in the allow-list
// (a binding that reaches `system`, a file port, the FFI) does not hand over the daemon's user. In the order the
// worker applies them:
//
//   1. before Guile starts (enter_sandbox_identity): no_new_privs, the unprivileged sandbox user when the daemon
//      runs as root (its groups dropped), and RLIMIT_NPROC for that user;
//   2. after Guile has started (at nice 15, one of at most --sandbox-starts at once) and before it evaluates any
//      client code: SCHED_IDLE for every thread (lower_to_idle), then (install_seccomp_wall) a seccomp filter,
//      on every thread, that answers EPERM to process creation and
//      execution, new sockets, creating, writing, renaming, linking and deleting files, signals and ptrace to
//      other processes, and the calls that change the system or the process's identity.
//
// Both return "" or a one-line reason; the worker does not serve without its wall.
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
/// when it does not. Throws std::runtime_error with a one-line reason: an unknown user, root itself, or a user
/// that cannot read scheme_dir (the worker loads its Scheme files from there after dropping to it).
SandboxIdentity resolve_sandbox_user(const std::string& name, const std::string& scheme_dir, int max_clients);

/// Step 1, before Guile starts and before any thread exists: no_new_privs, the user, RLIMIT_NPROC.
std::string enter_sandbox_identity(const SandboxIdentity& identity);

/// Step 2a: every thread of the process to SCHED_IDLE. Any thread of normal or real-time priority then runs
/// first, whatever the nice values, and wakes at once when a sandbox holds the CPU. A process may always lower
/// itself to it. The start (Guile's boot, ~0.3 s of CPU) stays at nice 15: capped by the daemon, it does not
/// wait behind every busy sandbox.
std::string lower_to_idle();

/// Step 2, after Guile has started and before client code: the seccomp filter, synchronised to every thread.
std::string install_seccomp_wall();

}  // namespace armmon::daemon
