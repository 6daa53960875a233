// SPDX-License-Identifier: Apache-2.0
// A session's sandbox process: `armmon serve --worker FD ...`, started by the daemon for each client that asks for
// an evaluation (docs/protocol.md, "The sandbox"). It has no cell: it evaluates the client's requests in a module
// of its own under (armmon sandbox)'s allow-list and limits, and sends each robot call to the daemon over FD (the
// channel of protocol/channel.h), which runs it and answers.
//
// The process limits itself before Guile starts: address space and data (the client's memory), CPU seconds (the
// client's CPU budget), no file may be written (RLIMIT_FSIZE 0), no core file, a few descriptors; every
// inherited descriptor but FD and 0-2 is closed; it dies with the daemon (PR_SET_PDEATHSIG); it starts at nice 15
// and evaluates under SCHED_IDLE, so the control thread and the daemon outrank every client's evaluation for the
// CPU. Behind the allow-list, a second wall (daemon/server/sandbox_wall.h): no_new_privs, an unprivileged user
// when the daemon runs as root, RLIMIT_NPROC, and a seccomp filter installed before the first client request.
#pragma once

#include <cstddef>

#include "daemon/server/sandbox_wall.h"

namespace armmon::daemon {

struct SandboxLimits {
  double request_seconds = 2.0;                         ///< CPU s of one request's evaluation
  std::size_t request_bytes = std::size_t{256} << 20;   ///< bytes one request may allocate
  std::size_t stack_words = std::size_t{1} << 20;       ///< VM stack of one request, in 8-byte words
  std::size_t client_bytes = std::size_t{512} << 20;    ///< address space of a session's process
  double client_seconds = 600;                          ///< CPU s of a session over its life
  bool may_write_stderr = false;                        ///< debugging: stderr is a file, so no RLIMIT_FSIZE
  bool scoring = false;  ///< ground truth ((armmon truth): hole-pose, peg-in-hole) bound in the session: serve --scoring
  SandboxIdentity identity;  ///< who the process becomes (serve --sandbox-user, when the daemon runs as root)
};

/// The worker's main: returns the process exit status.
int run_sandbox_worker(int fd, const SandboxLimits& limits);

}  // namespace armmon::daemon
