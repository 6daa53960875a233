// SPDX-License-Identifier: Apache-2.0
// The control token, a session's seat in it, and the heartbeat.
#include "daemon/server/control_token.h"

#include "daemon/control/control_loop.h"
#include "daemon/server/reply_text.h"

namespace armmon::daemon {

std::string ControlToken::take(std::uint64_t session) {
  if (held_by(session)) return "";
  if (holder_ != 0) {
    return error_reply("control-held", "client " + std::to_string(holder_) +
                                           " holds control; this client may only read until it releases it");
  }
  if (abandoned_motions_ > 0) {
    return error_reply("control-held", "the previous controller's motion is still being stopped; try again");
  }
  holder_ = session;
  return "";
}

namespace {

// A stage belongs to the strategy that set it: when control changes hands it would describe someone else's work.
void clear_stage(World& world) {
  if (world.stage.view().empty()) return;
  world.stage.set("");
  if (world.trace) world.trace->stage(world.cell.time(), world.stage.view());
}

}  // namespace

std::string ControlSeat::take() {
  const bool held = holds();
  std::string error = token_.take(session_);
  if (error.empty() && !held) {
    loop_.post([](World& world) {
      world.controller.restore_start_speeds();
      clear_stage(world);
    });
  }
  return error;
}

void ControlSeat::release() {
  stop_motion();
  if (holds()) loop_.post(clear_stage);
  token_.release();
}

std::uint64_t ControlSeat::call_started(bool motion) {
  call_running_ = true;
  motion_running_ = motion;
  // The motion's id, now: an abort from here on stops it, even before the robot thread starts it.
  motion_id_ = motion ? loop_.reserve_motion_id() : 0;
  return motion_id_;
}

void ControlSeat::call_ended() {
  call_running_ = false;
  motion_running_ = false;
  motion_id_ = 0;
}

void ControlSeat::stop_motion() {
  if (motion_running_) loop_.abort_through(motion_id_);
}

void ControlSeat::lose_motion() {
  if (motion_running_) loop_.protective_stop_through(motion_id_, ProtectiveCause::sandbox_lost);
}

void ControlSeat::leave() {
  // The arm first: a controller that leaves mid-motion stops it within a cycle.
  if (motion_running_) {
    loop_.abort_through(motion_id_);
    token_.motion_abandoned();
  }
  if (holds()) {
    loop_.post(clear_stage);
    token_.release();
  }
}

double Heartbeat::set(double seconds) {
  period_ = seconds >= 0.01 || seconds == 0 ? seconds : 0.01;
  touch();
  return period_;
}

void Heartbeat::touch() {
  if (period_ <= 0) {
    timer_.cancel();
    return;
  }
  timer_.expires_after(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_)));
  timer_.async_wait([missed = missed_](const boost::system::error_code& ec) {
    if (!ec && missed) missed();
  });
}

}  // namespace armmon::daemon
