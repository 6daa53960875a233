// SPDX-License-Identifier: Apache-2.0
// A session's request handler (the Asio example's request_handler: no socket): it reads one framed datum
// (docs/protocol.md), unwraps its tag, checks authentication, and either answers it itself, from the control
// thread's snapshot and the session's parts (ping, status, abort, auth, acquire-control, release-control,
// heartbeat, subscribe, unsubscribe, server-stats), or says what to evaluate in the session's sandbox. A new
// protocol request is one branch of answer() in request_handler.cc, plus its line in docs/protocol.md and its e2e
// test in tests/e2e/serve/.
#pragma once

#include <optional>
#include <string>

#include "daemon/server/server.h"

namespace armmon::protocol {
struct SexpNode;
}

namespace armmon::daemon {

class ControlSeat;
class Heartbeat;
class TelemetrySubscription;

class RequestHandler {
 public:
  /// What became of one request.
  struct Outcome {
    std::optional<std::string> tag;  ///< the request's (tag ID ...), if it had one
    bool evaluate = false;           ///< true: text is an expression for the sandbox; false: text is the reply
    std::string text;
    bool close = false;              ///< after the reply, close the connection (authentication failed)
  };

  /// The session's parts the protocol's own requests read and change.
  RequestHandler(Server::Impl& server, ControlSeat& seat, Heartbeat& heartbeat, TelemetrySubscription& telemetry);

  Outcome handle(const std::string& datum);
  /// An emergency session: every request but (abort), (status) and (ping) answers (error key message).
  void limit_to_emergency(std::string key, std::string message) {
    limited_key_ = std::move(key);
    limited_message_ = std::move(message);
  }
  /// (ok ALIST): the cell's snapshot, who holds control, the clients, the pace.
  std::string status_reply() const;

 private:
  /// The protocol's own requests: true and the reply in reply, or false: not one of them.
  bool answer(const protocol::SexpNode& request, std::string& reply);
  bool authenticate(const protocol::SexpNode& request) const;

  Server::Impl& server_;
  ControlSeat& seat_;
  Heartbeat& heartbeat_;
  TelemetrySubscription& telemetry_;
  bool authenticated_;
  std::string limited_key_, limited_message_;
};

}  // namespace armmon::daemon
