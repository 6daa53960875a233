// SPDX-License-Identifier: Apache-2.0
// The view's HTTP and WebSocket server (docs/view.md): one page (view_assets.h), and over a WebSocket at /ws the
// scene once per connection and the live frames at up to `hz` (meshcat's way). Its own io thread on Boost.Beast:
// the frames are read from the observer's snapshot (view_observer.h), never from the control thread; each client
// keeps only the latest frame while its last write is under way, so a slow browser drops frames and blocks no
// one. A replay server serves the page and a recorded trace (/replay.json) instead, which the page plays.
// Beast stays in view_server.cc: this header is cheap to include.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace armmon::daemon {
class ControlLoop;
}

namespace armmon::daemon::view {

class ViewObserver;

struct ViewOptions {
  std::string bind_address = "127.0.0.1";
  unsigned short port = 0;  ///< 0: an ephemeral port
  double hz = 60;           ///< frames per second to each live client
  int max_clients = 16;     ///< WebSocket clients at once (a browser is one); more are refused with 503
};

struct ViewStats {
  int clients = 0;
  std::uint64_t connections = 0;     ///< WebSocket connections accepted so far
  std::uint64_t frames_sent = 0;     ///< frames written to clients, all together
  std::uint64_t frames_dropped = 0;  ///< frames replaced by a newer one before they could be written
};

class ViewServer {
 public:
  /// A live view of loop: scene_json once per connection, then frames from observer. truth: the frames carry
  /// the ground truth. Binds and listens; throws std::runtime_error with the reason (a port in use).
  ViewServer(const ViewOptions& options, ControlLoop& loop, const ViewObserver& observer, std::string scene_json,
             bool truth);
  /// A replay: the page and replay_json (view_trace.h). Binds and listens; throws as above.
  ViewServer(const ViewOptions& options, std::string replay_json);
  ~ViewServer();  ///< stops and joins the io thread
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  /// "ADDRESS:PORT" actually bound.
  std::string endpoint() const;
  unsigned short port() const;
  /// Starts the io thread.
  void start();
  /// Serves on the calling thread until stop() (armmon view).
  void run();
  /// Thread-safe; run() returns, the io thread ends.
  void stop();
  ViewStats stats() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace armmon::daemon::view
