// SPDX-License-Identifier: Apache-2.0
// A blocking TCP connection to this machine's loopback, for the bench's own clients (daemon and view).
#pragma once

#include <string>

namespace armmon::daemon {

/// A connected socket to 127.0.0.1:port whose reads time out after receive_timeout_s (a fraction is kept). On
/// failure throws std::runtime_error "cannot connect to the WHAT on port PORT: reason".
int connect_loopback(int port, double receive_timeout_s, const std::string& what);

}  // namespace armmon::daemon
