// SPDX-License-Identifier: Apache-2.0
// The control token (docs/protocol.md, "Control"): at most one session may move the arm; the others read. A
// session that leaves mid-motion leaves that motion abandoned: the server stops it, and no one takes control until
// it has ended. The token is the server's; each session has a ControlSeat (its part in the token and its motion
// call in flight) and a Heartbeat (the timer that stops that motion when the controller's requests stop coming).
#pragma once

#include "daemon/server/io.h"

#include <cstdint>
#include <functional>
#include <string>

namespace armmon::daemon {

class ControlLoop;

class ControlToken {
 public:
  /// The session holding control, 0: none.
  std::uint64_t holder() const { return holder_; }
  bool held_by(std::uint64_t session) const { return holder_ == session; }
  /// Gives control to session: "" when it holds it now, else the error reply (held by another, or an abandoned
  /// motion is still being stopped).
  std::string take(std::uint64_t session);
  void release() { holder_ = 0; }

  void motion_abandoned() { ++abandoned_motions_; }
  void abandoned_motion_ended() {
    if (abandoned_motions_ > 0) --abandoned_motions_;
  }
  /// Motions of sessions that left, still being stopped.
  int abandoned_motions() const { return abandoned_motions_; }

 private:
  std::uint64_t holder_ = 0;
  int abandoned_motions_ = 0;
};

/// One session's part in the control token, and the robot call it has in flight (at most one: a sandbox waits for
/// each answer). A motion call's id is reserved when the call comes in, so an abort stops it even before the robot
/// thread starts it (ControlLoop::reserve_motion_id).
class ControlSeat {
 public:
  ControlSeat(ControlToken& token, ControlLoop& loop, std::uint64_t session)
      : token_(token), loop_(loop), session_(session) {}

  bool holds() const { return token_.held_by(session_); }
  /// "" on success, else the error reply. A client that takes control starts from the controller's start speeds.
  std::string take();
  /// Stops this session's motion, then gives control back.
  void release();

  /// A robot call starts (a motion or not); returns the motion id reserved for it, 0 for another call.
  std::uint64_t call_started(bool motion);
  /// Its answer came back.
  void call_ended();
  bool call_running() const { return call_running_; }
  bool motion_running() const { return motion_running_; }
  /// Aborts this session's motion, if one runs (and no motion requested after it).
  void stop_motion();
  /// The sandbox process that asked for the motion died while it ran: it ends with a protective stop,
  /// sandbox-lost (docs/faults.md), and the arm holds.
  void lose_motion();
  /// The session closes: a motion running is stopped and counted abandoned until its call returns; control goes.
  void leave();

 private:
  ControlToken& token_;
  ControlLoop& loop_;
  std::uint64_t session_;
  bool call_running_ = false;
  bool motion_running_ = false;
  std::uint64_t motion_id_ = 0;
};

/// A session's heartbeat (docs/protocol.md, "Heartbeat"): when no request comes within the period, missed runs
/// (on the io thread). Off until set.
class Heartbeat {
 public:
  explicit Heartbeat(asio::io_context& io) : timer_(io) {}
  void on_missed(std::function<void()> missed) { missed_ = std::move(missed); }
  /// The period in s: 0 turns it off, anything under 10 ms is 10 ms. Restarts it; returns the period kept.
  double set(double seconds);
  /// A request came: the period starts again.
  void touch();
  void cancel() { timer_.cancel(); }

 private:
  asio::steady_timer timer_;
  double period_ = 0;
  std::function<void()> missed_;
};

}  // namespace armmon::daemon
