// SPDX-License-Identifier: Apache-2.0
// The daemon of `armmon serve` (docs/protocol.md): TCP clients send S-expressions, one request each, and get one
// S-expression back. Boost.Asio on one io thread, which never touches Guile and never waits on the control thread:
//   - status, ping, abort, control and telemetry are answered by the io thread itself, from the control thread's
//     lock-free snapshot (daemon/server/server_telemetry.h);
//   - every other request is evaluated in the client's own sandbox process (daemon/server/sandbox_worker.h), whose
//     robot calls come back to the daemon and run on the session's robot thread (daemon/server/server_robot.h).
// Inside, the Asio example's split: the server (server_impl.h: acceptor, signals, the sessions, shutdown), a
// session per client (session.h: socket, framing, replies) owning its request handler (request_handler.h), its
// seat in the control token and heartbeat (control_token.h), its telemetry subscription (server_telemetry.h) and
// its sandbox (sandbox_process.h). Asio stays in those private headers (io.h is their common part): this one is
// cheap to include.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "daemon/server/sandbox_worker.h"

namespace armmon::daemon {

class ControlLoop;
class TelemetryHub;

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  unsigned short port = 7301;           ///< 0: an ephemeral port (printed on stdout)
  bool tcp = true;                      ///< false: the Unix socket only (--port none)
  std::string unix_path;                ///< a Unix socket endpoint too; empty: none
  unsigned unix_mode = 0600;            ///< its file's permissions: who may connect
  std::string token;                    ///< empty: no authentication (loopback only)
  int max_clients = 64;
  int emergency_slots = 8;              ///< connections past the limits that may only abort, status, ping
  int max_per_peer = 0;                 ///< full sessions per uid (Unix socket) or address (TCP); 0: 16, and
                                        ///< --max-clients for the loopback address (every local user is one)
  double request_deadline = 10;         ///< s from a request's first byte to its last
  std::size_t sandbox_budget_bytes = 0; ///< --client-mib summed over live sandboxes; 0: 3/4 of the machine's RAM
  double idle_timeout = 600;            ///< s without a request while nothing is outstanding
  std::size_t max_request_bytes = 64 * 1024;
  int max_depth = 64;
  std::size_t max_outstanding = 64;     ///< requests queued per client before the server stops reading
  std::size_t max_write_bytes = std::size_t{1} << 20;  ///< replies queued per client before it stops reading
  SandboxLimits sandbox;
  std::string executable;               ///< this program, for the sandbox processes
  bool sandbox_stderr = false;          ///< let sandbox processes write to the daemon's stderr (debugging)
  int sandbox_starts = 2;               ///< sandbox processes starting at once; the others wait their turn
};

class Server {
 public:
  /// Binds and listens; throws std::runtime_error with the reason.
  Server(const ServerOptions& options, ControlLoop& loop, TelemetryHub& hub);
  ~Server();  ///< joins the robot threads and reaps the sandbox processes (call outside Guile)
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// "ADDRESS:PORT" actually bound.
  std::string endpoint() const;
  /// Serves until SIGINT, SIGTERM or stop(): then the arm is stopped, every client gets a last event, and the
  /// connections close. Call outside Guile.
  void run();
  /// Thread-safe.
  void stop();

  struct Impl;  ///< opaque: Asio lives in server.cc

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace armmon::daemon
