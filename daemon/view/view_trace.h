// SPDX-License-Identifier: Apache-2.0
// A recorded trace (daemon/control/trace.h: the header's settings, one row per controller cycle, the `# command`
// and `# end` lines) as the view replays it: the scene from the header, and per row the joints (solved from the
// tool pose by the arm's own closed-form IK, near the row before), the tool pose, the wrench in C, the ALTER
// offset, and the trace's own truth columns (depth, contacts, normal). One JSON document the page plays.
#pragma once

#include <stdexcept>
#include <string>

namespace armmon::daemon::view {

/// A trace that cannot be replayed; what() is one line naming the file and what is wrong.
class TraceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads path and returns {"type":"replay","scene":{...},"frames":{...},"commands":[...]}. At most max_rows
/// frames (a longer trace is thinned evenly, its last row kept). Throws TraceError.
std::string replay_json(const std::string& path, std::size_t max_rows = 12000);

}  // namespace armmon::daemon::view
