// SPDX-License-Identifier: Apache-2.0
#include "daemon/cli/view_probe.h"

#include "daemon/cli/loopback_socket.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace armmon::daemon {

ViewProbe::ViewProbe(int port) {
  fd_ = connect_loopback(port, 0.2, "view");  // the reader looks at its stop flag this often
  // A fixed key: the server checks its form, and this client has no use for the accept hash.
  const std::string request = "GET /ws HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
                              "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  if (::send(fd_, request.data(), request.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(request.size())) {
    ::close(fd_);
    throw std::runtime_error("the view's handshake: cannot send");
  }
  std::string head;
  for (int waits = 0; head.find("\r\n\r\n") == std::string::npos;) {
    char chunk[4096];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n > 0) {
      head.append(chunk, static_cast<std::size_t>(n));
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && ++waits < 150) {
      continue;  // up to 30 s
    } else {
      ::close(fd_);
      throw std::runtime_error("the view closed or did not answer the handshake");
    }
  }
  const std::size_t end = head.find("\r\n\r\n") + 4;
  if (head.rfind("HTTP/1.1 101", 0) != 0) {
    ::close(fd_);
    throw std::runtime_error("the view refused the WebSocket: " + head.substr(0, head.find('\r')));
  }
  buffer_ = head.substr(end);
  thread_ = std::thread([this] { read_loop(); });
}

ViewProbe::~ViewProbe() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  ::close(fd_);
}

std::string ViewProbe::error() const { return failed_.load(std::memory_order_acquire) ? error_ : std::string(); }

bool ViewProbe::read_exact(char* out, std::size_t n) {
  std::size_t have = 0;
  const std::size_t from_buffer = std::min(n, buffer_.size());
  std::memcpy(out, buffer_.data(), from_buffer);
  buffer_.erase(0, from_buffer);
  have = from_buffer;
  while (have < n) {
    if (stop_.load(std::memory_order_relaxed)) return false;
    const ssize_t got = ::recv(fd_, out + have, n - have, 0);
    if (got > 0) {
      have += static_cast<std::size_t>(got);
    } else if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      continue;
    } else {
      error_ = got == 0 ? "the view closed the connection" : std::string("recv: ") + std::strerror(errno);
      failed_.store(true, std::memory_order_release);
      return false;
    }
  }
  return true;
}

void ViewProbe::read_loop() {
  std::vector<char> payload;
  constexpr char kFrame[] = "{\"type\":\"frame\"", kScene[] = "{\"type\":\"scene\"";
  while (!stop_.load(std::memory_order_relaxed)) {
    unsigned char head[2];
    if (!read_exact(reinterpret_cast<char*>(head), 2)) return;
    std::uint64_t n = head[1] & 0x7F;
    if (n >= 126) {
      unsigned char ext[8];
      const std::size_t k = n == 126 ? 2 : 8;
      if (!read_exact(reinterpret_cast<char*>(ext), k)) return;
      n = 0;
      for (std::size_t i = 0; i < k; ++i) n = (n << 8) | ext[i];
    }
    if (head[1] & 0x80) {  // a server never masks; skip a mask anyway
      char mask[4];
      if (!read_exact(mask, 4)) return;
    }
    if (n > (64u << 20)) {
      error_ = "a message of " + std::to_string(n) + " bytes";
      failed_.store(true, std::memory_order_release);
      return;
    }
    payload.resize(static_cast<std::size_t>(n));
    if (n && !read_exact(payload.data(), payload.size())) return;
    const int opcode = head[0] & 0x0F;
    if (opcode == 8) {
      error_ = "the view closed the WebSocket";
      failed_.store(true, std::memory_order_release);
      return;
    }
    // A message's first frame (text) has its type; continuations (opcode 0) of a long one are skipped.
    if (opcode == 1 && payload.size() >= sizeof kFrame - 1) {
      if (std::memcmp(payload.data(), kFrame, sizeof kFrame - 1) == 0) frames_.fetch_add(1, std::memory_order_relaxed);
      if (std::memcmp(payload.data(), kScene, sizeof kScene - 1) == 0) scenes_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

}  // namespace armmon::daemon
