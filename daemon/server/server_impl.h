// SPDX-License-Identifier: Apache-2.0
// The server's state behind server.h's Server: a private header of daemon/server. server.cc runs it (accept,
// signals, shutdown, the timers shared by every session); a session (session.h) and its parts read the options,
// the cell's snapshot, the control loop and the token from it, and hand it back what outlives them (a retired
// robot thread, a process to reap).
#pragma once

#include "daemon/server/io.h"

#include <signal.h>

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "daemon/server/control_token.h"
#include "daemon/server/memory_budget.h"
#include "daemon/server/sandbox_cpu_group.h"
#include "daemon/server/sandbox_process.h"  // Reaper
#include "daemon/server/sandbox_starts.h"
#include "daemon/server/server.h"
#include "daemon/server/server_robot.h"
#include "daemon/server/server_telemetry.h"

namespace armmon::daemon {

class Session;

// The server (the Asio example's server and connection manager): the acceptor, the signals, the sessions, the
// timers that serve them all (telemetry, housekeeping), and the clean shutdown.
struct Server::Impl {
  Impl(const ServerOptions& o, ControlLoop& l, TelemetryHub& h)
      : options(o), loop(l), hub(h), memory(o.sandbox_budget_bytes), cpu_group(), acceptor(io), unix_acceptor(io),
        signals(io, SIGINT, SIGTERM), telemetry_timer(io), housekeeping_timer(io), shutdown_timer(io),
        starts(o.sandbox_starts), reaper(io) {}
  ~Impl();

  void start_accept();
  void start_accept_unix();
  /// Admission (docs/protocol.md, "Security"): a full session, or one of the emergency slots that may only
  /// (abort), (status) and (ping) when the server or the peer is at its limit.
  void admit(stream_socket socket, std::string peer, bool loopback);
  /// A full session that sent no complete request within the request deadline of connecting, closed to make room.
  bool evict_unused();
  int per_peer_limit(bool loopback) const;
  void on_signal();
  void begin_shutdown();
  void finish_shutdown();
  void arm_telemetry();
  void arm_housekeeping();
  void session_closed(const std::shared_ptr<Session>& s);
  /// A session subscribed to telemetry (+1) or stopped (-1): the hub streams while anyone does.
  void subscribers_changed(int delta);

  ServerOptions options;
  ControlLoop& loop;
  TelemetryHub& hub;
  MemoryBudget memory;  // the sandboxes' reservations are released by handlers: it outlives io
  SandboxCpuGroup cpu_group;  // the sandboxes' processes together weigh one idle task
  std::map<std::string, PeerCpu> peer_cpu;  // CPU of each peer's sandboxes, kept across its connections
  asio::io_context io;  // destroyed after everything below that holds handlers
  tcp::acceptor acceptor;
  local_stream::acceptor unix_acceptor;
  bool unix_bound = false;  // the socket file is ours to remove
  std::map<std::string, int> peer_sessions;  // full sessions per peer
  int emergency_sessions = 0;
  asio::signal_set signals;
  asio::steady_timer telemetry_timer, housekeeping_timer, shutdown_timer;
  std::set<std::shared_ptr<Session>> sessions;
  std::uint64_t next_session_id = 1;
  ControlToken control;
  bool telemetry_armed = false;
  int subscribers = 0;
  bool shutting_down = false;
  std::vector<std::unique_ptr<RobotExecutor>> retired;  // robot threads of closed sessions, finishing a call
  std::vector<TelemetrySample> samples;
  std::uint64_t workers_started = 0;
  SandboxStarts starts;  // sandbox processes starting at once: at most options.sandbox_starts
  Reaper reaper;
  std::string endpoint;
};

}  // namespace armmon::daemon
