// SPDX-License-Identifier: Apache-2.0
// The Asio names the server's files share (the server's io side: one io thread; see server.h). A private header
// of daemon/server: server.h stays free of Asio.
#pragma once

#include <utility>  // before Asio (design §4b)

#include <boost/asio.hpp>
#include <chrono>

#include "protocol/channel.h"
#include "protocol/sexp_framer.h"
#include "protocol/sexp_view.h"

namespace armmon::daemon {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using local_stream = asio::local::stream_protocol;
using stream_socket = asio::generic::stream_protocol::socket;  // a session's socket: TCP or Unix
using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace armmon::daemon
