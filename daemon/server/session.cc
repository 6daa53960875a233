// SPDX-License-Identifier: Apache-2.0
// A session's socket and framing: reads feed the framer, each datum goes to the request handler, its answer or
// the sandbox's leaves as one line, back-pressure, the close.
#include "daemon/server/session.h"

#include "daemon/server/reply_text.h"
#include "daemon/server/server_impl.h"

namespace armmon::daemon {
namespace {

constexpr std::size_t kTelemetryQueueLimit = 256 * 1024;  // replies queued past this: telemetry is dropped

}  // namespace

Session::Session(Server::Impl& server, stream_socket socket, std::uint64_t id, std::string peer, std::string limited,
                 std::string message)
    : server_(server), peer_(std::move(peer)), limited_(!limited.empty()), socket_(std::move(socket)),
      framer_(protocol::FramerLimits{server.options.max_request_bytes, server.options.max_depth}),
      last_activity_(Clock::now()), connected_(last_activity_), seat_(server.control, server.loop, id),
      heartbeat_(server.io), handler_(server, seat_, heartbeat_, telemetry_),
      sandbox_(server, *this, seat_, server.peer_cpu[peer_]) {
  if (limited_) handler_.limit_to_emergency(std::move(limited), std::move(message));
}

void Session::start() {
  heartbeat_.on_missed([weak = weak_from_this()] {
    if (auto self = weak.lock()) self->heartbeat_missed();
  });
  read();
}

bool Session::paused() const {
  // What the daemon holds for the client: its replies and its requests waiting for the sandbox.
  return outstanding() >= server_.options.max_outstanding ||
         replies_.bytes() + sandbox_.queued_bytes() >= server_.options.max_write_bytes;
}

bool Session::replies_full() const { return replies_.bytes() >= server_.options.max_write_bytes; }

bool Session::overdue(double seconds) const {
  return partial_ && !closing_ && !was_paused_ && seconds_since(partial_since_) > seconds;
}

bool Session::idle_for(double seconds) const {
  const bool busy = outstanding() > 0 || telemetry_.active() || seat_.motion_running();
  return !busy && seconds_since(last_activity_) > seconds && !closing_;
}

void Session::read() {
  if (reading_ || closing_ || closed_ || close_when_done_) return;
  if (paused()) {
    was_paused_ = true;
    return;
  }
  if (was_paused_) {
    was_paused_ = false;
    partial_since_ = Clock::now();  // the deadline counts while the server reads, not while it made the client wait
  }
  reading_ = true;
  auto self = shared_from_this();
  socket_.async_read_some(asio::buffer(buffer_), [self](const boost::system::error_code& ec, std::size_t n) {
    self->reading_ = false;
    if (ec == asio::error::eof) return self->half_closed();
    if (ec) return self->close_now();
    self->on_read(n);
  });
}

void Session::on_read(std::size_t n) {
  if (closed_) return;
  // Bytes alone do not reset the idle timer (a byte a second would hold a slot for ever): complete requests do.
  framer_.feed(std::string_view(buffer_.data(), n));
  for (;;) {
    if (closing_ || closed_) return;
    protocol::FrameResult r = framer_.next();
    if (r.status == protocol::FrameStatus::incomplete) break;
    if (r.status == protocol::FrameStatus::bad) {
      // Requests framed before the bad byte are still answered, in order, then the error, then the close.
      ReplyQueue::Ticket ticket = replies_.reserve(std::nullopt);
      reply(ticket, error_reply(r.error_key, r.message + "; closing the connection"));
      close_when_done_ = true;
      return finish_if_done();
    }
    handle(r.datum);
  }
  if (framer_.buffered() > 0 && !partial_) {
    partial_ = true;
    partial_since_ = Clock::now();
  }
  read();
}

void Session::handle(const std::string& datum) {
  last_activity_ = Clock::now();
  used_ = true;
  partial_ = false;
  heartbeat_.touch();
  RequestHandler::Outcome outcome = handler_.handle(datum);
  ReplyQueue::Ticket ticket = replies_.reserve(std::move(outcome.tag));
  if (outcome.evaluate) return sandbox_.submit(std::move(outcome.text), std::move(ticket));
  reply(ticket, std::move(outcome.text));
  if (outcome.close) close_after_flush();
}

void Session::reply(ReplyQueue::Ticket& ticket, std::string reply) {
  if (closed_) return;
  replies_.fill(ticket, std::move(reply));
  if (!writing_) do_write();
  finish_if_done();
  read();
}

void Session::event(std::string line) {
  if (closed_) return;
  replies_.push(std::move(line));
  if (!writing_) do_write();
}

void Session::send_telemetry(const std::vector<TelemetrySample>& samples) {
  if (!telemetry_.active() || closed_) return;
  for (const TelemetrySample& sample : samples) {
    if (telemetry_.offer(sample.time, replies_.bytes() > kTelemetryQueueLimit) ==
        TelemetrySubscription::Offer::send) {
      event("(event telemetry " + sample_alist(sample) + ")");
    }
  }
}

void Session::heartbeat_missed() {
  if (closed_) return;
  if (seat_.motion_running() && seat_.holds()) {
    seat_.stop_motion();
    event("(event heartbeat-missed \"no request within the heartbeat: the motion was stopped\")");
  }
}

void Session::half_closed() {
  if (closed_) return;
  // Answer what came, then close. A motion still running is stopped: a peer's end of stream may be its crash,
  // and a controller that is gone must not leave the arm moving.
  close_when_done_ = true;
  input_closed_ = true;
  partial_ = false;
  if (seat_.motion_running()) seat_.stop_motion();
  finish_if_done();
}

void Session::do_write() {
  if (closed_) return;
  if (replies_.empty()) {
    writing_ = false;
    if (closing_) finish_close();
    return;
  }
  writing_ = true;
  auto self = shared_from_this();
  asio::async_write(socket_, asio::buffer(replies_.front()), [self](const boost::system::error_code& ec, std::size_t) {
    if (ec) return self->close_now();
    self->replies_.pop();
    self->last_activity_ = Clock::now();
    self->do_write();
    self->sandbox_.resume();  // and so does the sandbox's queue
    self->read();  // a paused reader resumes once replies drain
  });
}

void Session::close_after_flush() {
  closing_ = true;
  if (!writing_) finish_close();
}

void Session::finish_if_done() {
  if (close_when_done_ && !closed_ && outstanding() == 0) close_after_flush();
}

void Session::finish_close() {
  boost::system::error_code ignored;
  socket_.shutdown(tcp::socket::shutdown_send, ignored);
  close_now();
}

void Session::close_now() {
  if (closed_) return;
  closed_ = true;
  closing_ = true;
  boost::system::error_code ignored;
  socket_.close(ignored);
  heartbeat_.cancel();
  seat_.leave();  // the arm first: a controller that leaves mid-motion stops it within a cycle
  if (auto robot = sandbox_.close()) server_.retired.push_back(std::move(robot));
  if (telemetry_.unsubscribe()) server_.subscribers_changed(-1);
  server_.session_closed(shared_from_this());
}

}  // namespace armmon::daemon
