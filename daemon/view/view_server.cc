// SPDX-License-Identifier: Apache-2.0
// The view's server on Boost.Beast: an HTTP session per connection (the page's files, /replay.json, /stats), a
// WebSocket session per browser at /ws (the scene, then the frames). One io thread; see view_server.h.
#include "daemon/view/view_server.h"

#include <utility>  // before Asio (design §4b)

#include <fcntl.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <future>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "daemon/control/control_loop.h"
#include "daemon/view/view_assets.h"
#include "daemon/view/view_frame.h"
#include "daemon/view/view_observer.h"

namespace armmon::daemon::view {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

class WsSession;

// The command's name: the first word of its describe() text.
std::string stage_of(const std::string& command) { return command.substr(0, command.find(' ')); }

}  // namespace

struct ViewServer::Impl : std::enable_shared_from_this<ViewServer::Impl> {
  Impl(const ViewOptions& o) : options(o), acceptor(io), frame_timer(io) {}

  void listen();
  void start_accept();
  void tick();
  std::shared_ptr<const std::string> make_frame();
  std::string stats_json() const;

  ViewOptions options;
  asio::io_context io;
  tcp::acceptor acceptor;
  asio::steady_timer frame_timer;
  std::thread thread;
  std::string endpoint;
  std::set<std::shared_ptr<WsSession>> clients;  // io thread only
  bool stopping = false;

  // Live.
  ControlLoop* loop = nullptr;
  const ViewObserver* observer = nullptr;
  std::shared_ptr<const std::string> scene;
  bool truth = false;
  CommandInfo info;
  double info_generation = -1;
  std::optional<std::future<CommandInfo>> pending_info;
  double pending_generation = -1;
  // Replay.
  std::shared_ptr<const std::string> replay;

  std::atomic<int> client_count{0};
  std::atomic<std::uint64_t> connections{0}, frames_sent{0}, frames_dropped{0};
};

namespace {

using Impl = ViewServer::Impl;

// One browser's WebSocket: the messages that must arrive (the scene) in order, and the latest frame only.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, std::shared_ptr<Impl> server) : ws_(std::move(socket)), server_(std::move(server)) {}

  void run(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(64 * 1024);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->server_->clients.insert(self);
      self->server_->client_count.store(static_cast<int>(self->server_->clients.size()));
      self->server_->connections.fetch_add(1);
      if (self->server_->scene) self->send_always(self->server_->scene);
      self->read();
    });
  }

  void send_always(std::shared_ptr<const std::string> message) {
    if (writing_) {
      must_.push_back(std::move(message));
    } else {
      write(std::move(message));
    }
  }

  void offer_frame(std::shared_ptr<const std::string> frame) {
    if (closed_) return;
    if (writing_) {
      if (latest_) server_->frames_dropped.fetch_add(1);
      latest_ = std::move(frame);
    } else {
      write(std::move(frame));
    }
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).close();
  }

 private:
  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->drop();
      self->buffer_.clear();  // the page sends nothing we need; reading notices its close
      self->read();
    });
  }

  void write(std::shared_ptr<const std::string> message) {
    writing_ = true;
    current_ = std::move(message);
    ws_.text(true);
    ws_.async_write(asio::buffer(*current_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      self->current_.reset();
      if (ec) return self->drop();
      self->server_->frames_sent.fetch_add(1);
      if (!self->must_.empty()) {
        auto next = std::move(self->must_.front());
        self->must_.pop_front();
        self->write(std::move(next));
      } else if (self->latest_) {
        self->write(std::move(self->latest_));
      }
    });
  }

  // The browser went away (closed, reset, mid-frame or not): forget it; the server serves on.
  void drop() {
    close();
    server_->clients.erase(shared_from_this());
    server_->client_count.store(static_cast<int>(server_->clients.size()));
  }

  websocket::stream<beast::tcp_stream> ws_;
  std::shared_ptr<Impl> server_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> must_;
  std::shared_ptr<const std::string> latest_, current_;
  bool writing_ = false;
  bool closed_ = false;
};

// One HTTP connection: GET the page's files, /mode.json, /replay.json, /stats; or the upgrade to /ws.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, std::shared_ptr<Impl> server) : stream_(std::move(socket)), server_(std::move(server)) {}

  void read() {
    request_ = {};
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, request_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->shutdown();
      self->handle();
    });
  }

 private:
  void handle() {
    const std::string target(request_.target());
    const std::string path = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(request_)) {
      if (path == "/ws" && server_->scene &&
          static_cast<int>(server_->clients.size()) < server_->options.max_clients) {
        stream_.expires_never();
        // A small send buffer: a browser that reads slowly holds a few frames in the kernel, not seconds of them,
        // so what it does get is fresh and the rest drop here (WsSession keeps the latest only).
        beast::error_code ignored;
        stream_.socket().set_option(asio::socket_base::send_buffer_size(32 * 1024), ignored);
        std::make_shared<WsSession>(stream_.release_socket(), server_)->run(std::move(request_));
        return;
      }
      return respond(http::status::service_unavailable, "text/plain",
                     path == "/ws" && server_->scene ? "too many view clients\n" : "no live view here\n");
    }
    if (request_.method() != http::verb::get && request_.method() != http::verb::head) {
      return respond(http::status::method_not_allowed, "text/plain", "GET only\n");
    }
    if (path == "/mode.json") {
      return respond(http::status::ok, "application/json", server_->replay ? "{\"mode\":\"replay\"}" : "{\"mode\":\"live\"}");
    }
    if (path == "/replay.json" && server_->replay) return respond(http::status::ok, "application/json", *server_->replay);
    if (path == "/stats") return respond(http::status::ok, "application/json", server_->stats_json());
    if (const Asset* asset = find_asset(path)) {
      return respond(http::status::ok, content_type(asset->path), std::string(asset->data, asset->size));
    }
    respond(http::status::not_found, "text/plain", "not found: " + path + "\n");
  }

  void respond(http::status status, const char* type, std::string body) {
    auto response = std::make_shared<http::response<http::string_body>>(status, request_.version());
    response->set(http::field::server, "armmon view");
    response->set(http::field::content_type, type);
    response->set(http::field::cache_control, "no-store");
    response->keep_alive(request_.keep_alive());
    if (request_.method() != http::verb::head) response->body() = std::move(body);
    response->prepare_payload();
    http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
      if (ec || !response->keep_alive()) return self->shutdown();
      self->read();
    });
  }

  void shutdown() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
  }

  beast::tcp_stream stream_;
  std::shared_ptr<Impl> server_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
};

}  // namespace

void ViewServer::Impl::listen() {
  beast::error_code ec;
  const auto address = asio::ip::make_address(options.bind_address, ec);
  if (ec) throw std::runtime_error("--view: not an IP address: " + options.bind_address);
  const tcp::endpoint where(address, options.port);
  acceptor.open(where.protocol(), ec);
  if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor.bind(where, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + options.bind_address + ":" + std::to_string(options.port) +
                             " for the view: " + ec.message());
  }
  fcntl(acceptor.native_handle(), F_SETFD, FD_CLOEXEC);
  const tcp::endpoint bound = acceptor.local_endpoint();
  endpoint = bound.address().to_string() + ":" + std::to_string(bound.port());
}

void ViewServer::Impl::start_accept() {
  acceptor.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == asio::error::operation_aborted || self->stopping) return;
      return self->start_accept();
    }
    fcntl(socket.native_handle(), F_SETFD, FD_CLOEXEC);
    beast::error_code ignored;
    socket.set_option(tcp::no_delay(true), ignored);
    std::make_shared<HttpSession>(std::move(socket), self)->read();
    self->start_accept();
  });
}

std::shared_ptr<const std::string> ViewServer::Impl::make_frame() {
  ViewSample s;
  if (!observer->snapshot(s)) return nullptr;
  // The command's words come from the control loop, asked off its cycle when they change; never waited on.
  if (pending_info && pending_info->wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    try {
      info = pending_info->get();
      info_generation = pending_generation;
    } catch (const std::exception&) {
      info_generation = -1;
    }
    pending_info.reset();
  }
  if (!pending_info && s.command_generation != info_generation) {
    pending_generation = s.command_generation;
    pending_info = loop->post([](World& w) {
      CommandInfo i;
      if (const Motion* m = w.controller.motion()) {
        i.command = m->describe();
        i.stage = i.command.empty() ? "moving" : stage_of(i.command);
      } else {
        i.stage = "idle";
      }
      const Completion& c = w.controller.last_completion();
      if (c.end_time > 0) {
        i.reason = to_string(c.outcome);
        i.detail = c.detail;
      }
      return i;
    });
  }
  return std::make_shared<const std::string>(frame_json(s, info, truth));
}

void ViewServer::Impl::tick() {
  const auto period = std::chrono::duration_cast<asio::steady_timer::duration>(std::chrono::duration<double>(1.0 / options.hz));
  frame_timer.expires_at(frame_timer.expiry() + period);
  if (frame_timer.expiry() < asio::steady_timer::clock_type::now()) {
    frame_timer.expires_after(period);  // fell behind (a loaded machine): keep the beat from now, never a burst
  }
  frame_timer.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (ec || self->stopping) return;
    if (!self->clients.empty()) {
      if (auto frame = self->make_frame()) {
        const std::vector<std::shared_ptr<WsSession>> all(self->clients.begin(), self->clients.end());
        for (const auto& c : all) c->offer_frame(frame);
      }
    }
    self->tick();
  });
}

std::string ViewServer::Impl::stats_json() const {
  return "{\"clients\":" + std::to_string(client_count.load()) + ",\"connections\":" +
         std::to_string(connections.load()) + ",\"frames_sent\":" + std::to_string(frames_sent.load()) +
         ",\"frames_dropped\":" + std::to_string(frames_dropped.load()) + "}";
}

ViewServer::ViewServer(const ViewOptions& options, ControlLoop& loop, const ViewObserver& observer,
                       std::string scene_json, bool truth)
    : impl_(std::make_shared<Impl>(options)) {
  impl_->loop = &loop;
  impl_->observer = &observer;
  impl_->scene = std::make_shared<const std::string>(std::move(scene_json));
  impl_->truth = truth;
  impl_->listen();
}

ViewServer::ViewServer(const ViewOptions& options, std::string replay_json) : impl_(std::make_shared<Impl>(options)) {
  impl_->replay = std::make_shared<const std::string>(std::move(replay_json));
  impl_->listen();
}

ViewServer::~ViewServer() {
  stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  // Handlers still queued hold the Impl; the io_context's destruction (with the last of them) releases it.
  impl_->io.restart();
  impl_->io.poll();
}

std::string ViewServer::endpoint() const { return impl_->endpoint; }
unsigned short ViewServer::port() const { return impl_->acceptor.local_endpoint().port(); }

void ViewServer::run() {
  impl_->start_accept();
  if (impl_->scene) {
    impl_->frame_timer.expires_after(std::chrono::milliseconds(1));
    impl_->tick();
  }
  impl_->io.run();
}

void ViewServer::start() {
  impl_->thread = std::thread([this] { run(); });
}

void ViewServer::stop() {
  asio::post(impl_->io, [impl = impl_] {
    impl->stopping = true;
    beast::error_code ignored;
    impl->acceptor.close(ignored);
    impl->frame_timer.cancel();
    const std::vector<std::shared_ptr<WsSession>> all(impl->clients.begin(), impl->clients.end());
    for (const auto& c : all) c->close();
    impl->clients.clear();
    impl->io.stop();
  });
}

ViewStats ViewServer::stats() const {
  return ViewStats{impl_->client_count.load(), impl_->connections.load(), impl_->frames_sent.load(),
                   impl_->frames_dropped.load()};
}

}  // namespace armmon::daemon::view
