// SPDX-License-Identifier: Apache-2.0
// A session's sandbox as the daemon sees it (daemon/server/sandbox_worker.h is the process's own side): the
// requests waiting for it and the one in it, the process (spawned on the first evaluation, again after one ends),
// the channel's I/O, the robot calls the process sends back (run on the session's robot thread), what its requests
// cost against the limits, and the reply when the process ends. The session owns it; the reaper that collects
// ended processes is the server's.
#pragma once

#include "daemon/server/io.h"

#include <sys/types.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "daemon/server/reply_queue.h"
#include "daemon/server/sandbox_worker.h"
#include "daemon/server/server.h"

namespace armmon::daemon {

class ControlSeat;
class RobotExecutor;
class Session;

// Reaps sandbox processes off the io thread (a large process can take a while to die).
class Reaper {
 public:
  explicit Reaper(asio::io_context& io) : io_(io), thread_([this] { run(); }) {}
  ~Reaper();
  /// Waits for pid off the io thread, then posts done(wait status) to the io thread.
  void reap(pid_t pid, std::function<void(int)> done);

 private:
  void run();

  asio::io_context& io_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::pair<pid_t, std::function<void(int)>>> queue_;
  bool stopping_ = false;
  std::thread thread_;
};

/// The CPU a peer's sandboxes used (docs/protocol.md, "Security"): the server keeps one per peer (uid on the Unix
/// socket, address on TCP) across its connections, so reconnecting does not start a fresh budget. It refills at
/// --client-seconds per hour.
struct PeerCpu {
  double used = 0;  // s
  Clock::time_point at = Clock::now();
  /// Refills for the time since the last look; returns the s used.
  double refilled(double per_hour) {
    const Clock::time_point now = Clock::now();
    used = std::max(0.0, used - std::chrono::duration<double>(now - at).count() * per_hour / 3600);
    at = now;
    return used;
  }
};

/// What a session's requests cost (docs/protocol.md, "Limits"): CPU over the peer's sessions, and the request in
/// flight's CPU and wall time, less its time in robot calls (a motion's time is the arm's, not the client's).
class SandboxBudget {
 public:
  SandboxBudget(const SandboxLimits& limits, PeerCpu& peer) : limits_(limits), peer_(peer) {}
  /// CPU s left to the peer.
  double remaining() const { return limits_.client_seconds - peer_.refilled(limits_.client_seconds); }
  bool spent() const { return remaining() < 0; }

  /// cpu: the process's CPU clock, s; waited: how long it has waited for a CPU, s (its run queue delay).
  void request_started(double cpu, double waited = 0);
  void request_ended(double cpu);
  /// The process died with the request: what it used is unknown, so a whole request is charged.
  void request_lost() { peer_.used += limits_.request_seconds; }
  void robot_call_started() { robot_since_ = Clock::now(); }
  void robot_call_ended() { robot_wait_ += seconds_since(robot_since_); }
  /// The watchdog's backstop (behind the sandbox's own limits, for single primitives that never reach a safe
  /// point): "time-limit", "client-time-limit", or nullptr while the request is within both. The wall-clock part
  /// leaves out the time the process waited for a CPU: a sandbox runs SCHED_IDLE, and a machine busy with
  /// anything else may keep it waiting for as long as it likes without that being the request's fault.
  const char* overrun(double cpu, bool in_robot_call, double waited = 0) const;

 private:
  const SandboxLimits& limits_;
  PeerCpu& peer_;  // s of sandbox CPU over the peer's sessions
  double request_cpu_start_ = 0;
  double request_waited_start_ = 0;
  Clock::time_point request_wall_start_;
  double robot_wait_ = 0;  // s of the request in flight spent in robot calls
  Clock::time_point robot_since_;
};

class SandboxProcess {
 public:
  /// session: where replies and events go; seat: the session's part in the control token, for robot calls;
  /// peer: the CPU budget it shares with the peer's other sessions.
  SandboxProcess(Server::Impl& server, Session& session, ControlSeat& seat, PeerCpu& peer);
  ~SandboxProcess();
  SandboxProcess(const SandboxProcess&) = delete;
  SandboxProcess& operator=(const SandboxProcess&) = delete;

  /// An expression to evaluate: queued, sent in turn; its reply goes to ticket.
  void submit(std::string text, ReplyQueue::Ticket ticket);
  /// Requests queued or in the sandbox.
  std::size_t requests() const { return jobs_.size() + (in_flight_ ? 1 : 0); }
  /// Bytes of the requests queued for it: held for the client, counted against its memory bound.
  std::size_t queued_bytes() const { return queued_bytes_; }
  /// The session's replies drained: the next request may go in (a full reply queue holds them back).
  void resume() { pump(); }
  /// Kills the process, if one runs; reason words its exit (time-limit, closed, shutdown).
  void kill(const std::string& reason);
  /// The session closes: the process is killed and its channel closed. Returns the robot thread, stopped, to be
  /// retired (it may be finishing a call).
  std::unique_ptr<RobotExecutor> close();

  // The daemon's shutdown (Server::Impl::~Impl), each a pass over every session in this order:
  void stop_robot();  ///< the robot thread takes no more calls
  void join_robot();  ///< and is joined
  void wait_exit();   ///< the process is waited for, if it has not ended

 private:
  struct Child;  // one process and the daemon's end of its channel (sandbox_process.cc)
  struct Job {
    std::uint64_t id;
    std::string text;
    ReplyQueue::Ticket ticket;
  };

  void pump();
  bool take_start_slot();
  bool resume_start(const std::weak_ptr<Session>& weak);
  void start_ended(Child& child);
  void spawn();
  /// The budget's part of a start: the reservation from the sandboxes' memory budget; false (and the first
  /// request answered) when it does not fit.
  bool reserve_memory();
  /// A result that says out-of-memory: the process's heap is spent, so it is replaced, not reused.
  bool replace_if_out_of_memory(std::string& reply);
  void fail_first(std::string reply);
  void read();
  void write(std::string frame);
  void do_write();
  void on_frame(protocol::ChannelFrame frame);
  void robot_call(std::uint64_t seq, const std::string& text);
  void arm_watchdog();
  void ended();
  void exited(const std::shared_ptr<Child>& child, int status);

  Server::Impl& server_;
  Session& session_;
  ControlSeat& seat_;
  std::deque<Job> jobs_;
  std::optional<Job> in_flight_;
  std::uint64_t next_job_ = 1;
  std::size_t queued_bytes_ = 0;
  std::shared_ptr<Child> child_;
  bool start_queued_ = false;  // waiting for a start slot (server's SandboxStarts)
  SandboxBudget budget_;
  asio::steady_timer watchdog_;
  std::unique_ptr<RobotExecutor> executor_;  // the session's robot thread, started by its first robot call
};

}  // namespace armmon::daemon
