// SPDX-License-Identifier: Apache-2.0
// One client's session (the Asio example's connection): its socket, the framer in front of it, and its replies on
// their way out, bounded in bytes. It owns the session's parts, each with its own state: the request handler
// (request_handler.h: what each request is, and the protocol's own answers), the seat in the control token and the
// heartbeat (control_token.h), the telemetry subscription (server_telemetry.h) and the sandbox
// (sandbox_process.h: evaluations, robot calls, limits). A private header of daemon/server.
#pragma once

#include "daemon/server/io.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "daemon/server/control_token.h"
#include "daemon/server/reply_queue.h"
#include "daemon/server/request_handler.h"
#include "daemon/server/sandbox_process.h"
#include "daemon/server/server.h"
#include "daemon/server/server_telemetry.h"

namespace armmon::daemon {

class Session : public std::enable_shared_from_this<Session> {
 public:
  /// peer: "uid N" or "address A", whose CPU budget the session shares; limited: "" for a full session, else
  /// the error key of the limit it is past (too-many-clients, too-many-from-peer): an emergency session, which
  /// may only (abort), (status) and (ping), and which message explains.
  Session(Server::Impl& server, stream_socket socket, std::uint64_t id, std::string peer, std::string limited = "",
          std::string message = "");
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void start();
  /// A request's reply, to where its ticket says (in order, or under its tag).
  void reply(ReplyQueue::Ticket& ticket, std::string reply);
  /// An event (or a last error), sent at once.
  void event(std::string line);
  /// Sends what is queued, then closes.
  void close_after_flush();
  /// Closes now: the session's motion stops, its control goes, its sandbox is killed.
  void close_now();
  bool closed() const { return closed_; }
  /// The client shut its sending side: its pending requests are answered, but no motion starts for it.
  bool input_closed() const { return input_closed_; }
  const std::string& peer() const { return peer_; }
  bool limited() const { return limited_; }
  Clock::time_point connected() const { return connected_; }

  /// Nothing outstanding, no subscription, no motion, and no request for seconds.
  bool idle_for(double seconds) const;
  /// A request begun and not complete for seconds (while the server was reading): the request deadline.
  bool overdue(double seconds) const;
  /// No complete request yet, seconds after connecting: may be evicted to make room.
  bool unused_for(double seconds) const { return !used_ && !closing_ && seconds_since(connected_) > seconds; }
  /// The replies queued reach the client's bound: its sandbox takes no more requests until they drain.
  bool replies_full() const;
  /// This period's telemetry samples: those due under the subscription, unless the client is too far behind.
  void send_telemetry(const std::vector<TelemetrySample>& samples);
  SandboxProcess& sandbox() { return sandbox_; }

 private:
  void read();
  void on_read(std::size_t n);
  void handle(const std::string& datum);
  void do_write();
  void finish_close();
  void finish_if_done();
  void heartbeat_missed();
  /// The client shut its sending side: what it sent is answered, then the connection closes.
  void half_closed();
  /// Too much outstanding or queued: stop reading until it drains.
  bool paused() const;
  std::size_t outstanding() const { return replies_.waiting() + sandbox_.requests(); }

  Server::Impl& server_;
  std::string peer_;
  bool limited_;
  // the socket and its framing
  stream_socket socket_;
  protocol::SexpFramer framer_;
  std::array<char, 16384> buffer_{};
  bool reading_ = false;
  bool writing_ = false;
  bool closing_ = false;
  bool closed_ = false;
  bool close_when_done_ = false;  // a framing error or a half-close: answer what came before it, then close
  bool input_closed_ = false;
  bool was_paused_ = false;
  Clock::time_point last_activity_;  // the last complete request (or reply written): the idle timer
  Clock::time_point connected_;
  bool used_ = false;                // a complete request came
  bool partial_ = false;             // a request begun, not complete
  Clock::time_point partial_since_;
  ReplyQueue replies_;
  // its parts
  ControlSeat seat_;
  Heartbeat heartbeat_;
  TelemetrySubscription telemetry_;
  RequestHandler handler_;
  SandboxProcess sandbox_;
};

}  // namespace armmon::daemon
