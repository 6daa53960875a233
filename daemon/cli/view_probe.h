// SPDX-License-Identifier: Apache-2.0
// A scripted view client for `armmon bench --realtime --view-clients N`: a WebSocket to the daemon's /ws (RFC 6455
// over a plain socket; nothing it sends after the handshake) counting the frames it receives, on its own thread.
// What it measures is the server's rate to one reader that keeps up; a browser also draws (docs/view.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

namespace armmon::daemon {

class ViewProbe {
 public:
  /// Connects to 127.0.0.1:port/ws and reads on its own thread; throws std::runtime_error if the upgrade fails.
  explicit ViewProbe(int port);
  ~ViewProbe();  ///< stops and joins
  ViewProbe(const ViewProbe&) = delete;
  ViewProbe& operator=(const ViewProbe&) = delete;

  /// Frames (`"type":"frame"` messages) received so far; scenes are counted apart.
  std::uint64_t frames() const { return frames_.load(std::memory_order_relaxed); }
  std::uint64_t scenes() const { return scenes_.load(std::memory_order_relaxed); }
  /// Why reading stopped early ("" while it reads).
  std::string error() const;

 private:
  void read_loop();
  bool read_exact(char* out, std::size_t n);

  int fd_ = -1;
  std::string buffer_;  // bytes read past the handshake's end
  std::atomic<bool> stop_{false};
  std::atomic<bool> failed_{false};
  std::string error_;  // written once before failed_ is set
  std::atomic<std::uint64_t> frames_{0}, scenes_{0};
  std::thread thread_;
};

}  // namespace armmon::daemon
