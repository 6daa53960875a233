// SPDX-License-Identifier: Apache-2.0
// The server: the acceptor, the signals, the sessions, the timers shared by them all (telemetry, housekeeping),
// and the clean shutdown. See server.h and docs/protocol.md; a session is session.h.
#include "daemon/server/server.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/control/control_loop.h"
#include "daemon/server/reply_text.h"
#include "daemon/server/server_impl.h"
#include "daemon/server/session.h"

namespace armmon::daemon {
namespace {

using protocol::format_number;

constexpr auto kTelemetryPeriod = std::chrono::milliseconds(5);

// The Unix socket endpoint: its file's mode is its access control, so it is created with that mode (not
// loosened for a moment), and a stale file of a daemon that died is replaced, a live one's refused.
void bind_unix(Server::Impl& s) {
  const std::string& path = s.options.unix_path;
  struct stat st{};
  if (lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) throw std::runtime_error("--unix " + path + ": exists and is not a socket");
    local_stream::socket probe(s.io);
    boost::system::error_code ec;
    probe.connect(local_stream::endpoint(path), ec);
    if (!ec) throw std::runtime_error("--unix " + path + ": another server is listening there");
    ::unlink(path.c_str());
  }
  boost::system::error_code ec;
  s.unix_acceptor.open(local_stream(), ec);
  if (!ec) {
    const mode_t mask = ::umask(0777 & ~s.options.unix_mode);
    s.unix_acceptor.bind(local_stream::endpoint(path), ec);
    ::umask(mask);
  }
  if (!ec) {
    s.unix_bound = true;
    if (::chmod(path.c_str(), s.options.unix_mode) != 0) ec.assign(errno, boost::system::system_category());
  }
  if (!ec) s.unix_acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen on the Unix socket " + path + ": " + ec.message());
  fcntl(s.unix_acceptor.native_handle(), F_SETFD, FD_CLOEXEC);
  if (s.endpoint.empty()) s.endpoint = "unix:" + path;
}

}  // namespace

Server::Impl::~Impl() {
  // Robot threads first (they may be finishing an aborted motion), then the processes. One abort stops every
  // motion requested so far, a session's call waiting for its robot thread among them (its id was reserved when
  // the call came in); no call comes in after this.
  loop.request_abort();
  for (const auto& s : sessions) {
    s->sandbox().stop_robot();
    s->sandbox().kill("shutdown");
  }
  for (const auto& s : sessions) s->sandbox().join_robot();
  retired.clear();
  for (const auto& s : sessions) s->sandbox().wait_exit();
  if (unix_bound) ::unlink(options.unix_path.c_str());
}

void Server::Impl::start_accept() {
  acceptor.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (ec) {
      if (ec == asio::error::operation_aborted || shutting_down) return;
      return start_accept();
    }
    fcntl(socket.native_handle(), F_SETFD, FD_CLOEXEC);
    boost::system::error_code ignored;
    socket.set_option(tcp::no_delay(true), ignored);
    const tcp::endpoint remote = socket.remote_endpoint(ignored);
    const asio::ip::address address = remote.address();
    const bool loopback = address.is_loopback() ||
                          (address.is_v6() && address.to_v6().is_v4_mapped() &&
                           asio::ip::make_address_v4(asio::ip::v4_mapped, address.to_v6()).is_loopback());
    admit(stream_socket(std::move(socket)), "address " + address.to_string(), loopback);
    start_accept();
  });
}

void Server::Impl::start_accept_unix() {
  unix_acceptor.async_accept([this](const boost::system::error_code& ec, local_stream::socket socket) {
    if (ec) {
      if (ec == asio::error::operation_aborted || shutting_down) return;
      return start_accept_unix();
    }
    fcntl(socket.native_handle(), F_SETFD, FD_CLOEXEC);
    ucred cred{};
    socklen_t len = sizeof cred;
    std::string peer = "uid ?";
    if (getsockopt(socket.native_handle(), SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0) {
      peer = "uid " + std::to_string(cred.uid);
    }
    admit(stream_socket(std::move(socket)), peer, false);
    start_accept_unix();
  });
}

int Server::Impl::per_peer_limit(bool loopback) const {
  if (options.max_per_peer > 0) return options.max_per_peer;
  return loopback ? options.max_clients : 16;
}

bool Server::Impl::evict_unused() {
  std::shared_ptr<Session> oldest;
  for (const auto& s : sessions) {
    if (!s->limited() && s->unused_for(options.request_deadline) && (!oldest || s->connected() < oldest->connected())) {
      oldest = s;
    }
  }
  if (!oldest) return false;
  oldest->event("(event closing evicted \"no complete request within " + format_number(options.request_deadline) +
                " s of connecting, and the server is full\")");
  oldest->close_now();  // at once: its slot is the newcomer's
  return true;
}

void Server::Impl::admit(stream_socket socket, std::string peer, bool loopback) {
  const int full = static_cast<int>(sessions.size()) - emergency_sessions;
  const int limit = per_peer_limit(loopback);
  std::string key, message;
  const auto counted = peer_sessions.find(peer);
  const bool peer_full = counted != peer_sessions.end() && counted->second >= limit;
  if (full >= options.max_clients && (peer_full || !evict_unused())) {
    key = "too-many-clients";
    message = "the server has " + std::to_string(full) + " clients, its limit";
  } else if (peer_full) {
    key = "too-many-from-peer";
    message = peer + " has " + std::to_string(limit) + " connections, its limit";
  }
  if (key.empty()) {
    ++peer_sessions[peer];
    auto session = std::make_shared<Session>(*this, std::move(socket), next_session_id++, std::move(peer));
    sessions.insert(session);
    return session->start();
  }
  // Past a limit, the stop still gets through: an emergency session, the oldest of them closed when all are taken.
  if (emergency_sessions >= options.emergency_slots) {
    std::shared_ptr<Session> oldest;
    for (const auto& s : sessions) {
      if (s->limited() && !s->closed() && (!oldest || s->connected() < oldest->connected())) oldest = s;
    }
    if (oldest) {
      oldest->event("(event closing " + key + " \"an emergency slot was needed for a newer connection\")");
      oldest->close_now();
    }
  }
  message += ": this connection may only send (abort), (status) and (ping)";
  ++emergency_sessions;
  auto session = std::make_shared<Session>(*this, std::move(socket), next_session_id++, std::move(peer), key, message);
  sessions.insert(session);
  session->event("(event " + key + " " + protocol::quote_string(message) + ")");
  session->start();
}

void Server::Impl::session_closed(const std::shared_ptr<Session>& s) {
  if (sessions.erase(s) == 0) return;
  if (s->limited()) {
    --emergency_sessions;
  } else if (--peer_sessions[s->peer()] <= 0) {
    peer_sessions.erase(s->peer());
  }
  if (shutting_down && sessions.empty()) finish_shutdown();
}

void Server::Impl::subscribers_changed(int delta) {
  subscribers += delta;
  hub.set_streaming(subscribers > 0);
  if (subscribers > 0) {
    arm_telemetry();
  }
}

void Server::Impl::arm_telemetry() {
  if (telemetry_armed) return;
  telemetry_armed = true;
  telemetry_timer.expires_after(kTelemetryPeriod);
  telemetry_timer.async_wait([this](const boost::system::error_code& ec) {
    telemetry_armed = false;
    if (ec) return;
    samples.clear();
    hub.drain(samples);
    for (const auto& s : sessions) s->send_telemetry(samples);
    if (subscribers > 0) arm_telemetry();
  });
}

void Server::Impl::arm_housekeeping() {
  housekeeping_timer.expires_after(std::chrono::milliseconds(500));
  housekeeping_timer.async_wait([this](const boost::system::error_code& ec) {
    if (ec) return;
    for (auto it = retired.begin(); it != retired.end();) {
      it = (*it)->finished() ? retired.erase(it) : it + 1;
    }
    std::vector<std::shared_ptr<Session>> idle, overdue;
    for (const auto& s : sessions) {
      // An emergency session is for a stop or a look: it has the request deadline to send its next one.
      if (s->idle_for(s->limited() ? options.request_deadline : options.idle_timeout)) idle.push_back(s);
      if (s->overdue(options.request_deadline)) overdue.push_back(s);
    }
    for (const auto& s : idle) {
      s->event("(event closing idle-timeout \"no request for " +
               format_number(s->limited() ? options.request_deadline : options.idle_timeout) + " s\")");
      s->close_after_flush();
    }
    for (const auto& s : overdue) {
      s->event(error_reply("request-deadline", "a request must be complete within " +
                                                   format_number(options.request_deadline) +
                                                   " s of its first byte; closing the connection"));
      s->close_after_flush();
    }
    // A peer's CPU budget is kept while it has sessions or has not yet refilled.
    for (auto it = peer_cpu.begin(); it != peer_cpu.end();) {
      const bool idle_peer = it->second.refilled(options.sandbox.client_seconds) <= 0 &&
                             peer_sessions.find(it->first) == peer_sessions.end();
      bool in_use = false;
      for (const auto& s : sessions) in_use = in_use || s->peer() == it->first;
      it = idle_peer && !in_use ? peer_cpu.erase(it) : std::next(it);
    }
    arm_housekeeping();
  });
}

void Server::Impl::on_signal() {
  signals.async_wait([this](const boost::system::error_code& ec, int) {
    if (ec) return;
    begin_shutdown();
  });
}

void Server::Impl::begin_shutdown() {
  if (shutting_down) return;
  shutting_down = true;
  boost::system::error_code ignored;
  acceptor.close(ignored);
  unix_acceptor.close(ignored);
  signals.cancel(ignored);
  loop.request_abort();  // the arm stops
  std::vector<std::shared_ptr<Session>> all(sessions.begin(), sessions.end());
  for (const auto& s : all) {
    s->sandbox().kill("shutdown");
    s->event("(event shutdown \"the daemon is stopping\")");
    s->close_after_flush();
  }
  if (sessions.empty()) return finish_shutdown();
  shutdown_timer.expires_after(std::chrono::seconds(2));
  shutdown_timer.async_wait([this](const boost::system::error_code& e) {
    if (e) return;
    std::vector<std::shared_ptr<Session>> left(sessions.begin(), sessions.end());
    for (const auto& s : left) s->close_now();
    finish_shutdown();
  });
}

void Server::Impl::finish_shutdown() {
  loop.request_abort();
  shutdown_timer.cancel();
  housekeeping_timer.cancel();
  telemetry_timer.cancel();
  io.stop();
}

Server::Server(const ServerOptions& options, ControlLoop& loop, TelemetryHub& hub)
    : impl_(std::make_unique<Impl>(options, loop, hub)) {
  Impl& s = *impl_;
  boost::system::error_code ec;
  if (options.tcp) {
    const auto address = asio::ip::make_address(options.bind_address, ec);
    if (ec) throw std::runtime_error("--bind: not an IP address: " + options.bind_address);
    const tcp::endpoint endpoint(address, options.port);
    s.acceptor.open(endpoint.protocol(), ec);
    if (!ec) s.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) s.acceptor.bind(endpoint, ec);
    if (!ec) s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("cannot listen on " + options.bind_address + ":" + std::to_string(options.port) +
                                     ": " + ec.message());
    fcntl(s.acceptor.native_handle(), F_SETFD, FD_CLOEXEC);
    const tcp::endpoint bound = s.acceptor.local_endpoint();
    s.endpoint = bound.address().to_string() + ":" + std::to_string(bound.port());
  }
  if (!options.unix_path.empty()) bind_unix(s);
}

Server::~Server() = default;

std::string Server::endpoint() const { return impl_->endpoint; }

void Server::run() {
  Impl& s = *impl_;
  if (s.options.tcp) s.start_accept();
  if (!s.options.unix_path.empty()) s.start_accept_unix();
  s.on_signal();
  s.arm_housekeeping();
  s.io.run();
}

void Server::stop() {
  asio::post(impl_->io, [this] { impl_->begin_shutdown(); });
}

}  // namespace armmon::daemon
