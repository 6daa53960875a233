// SPDX-License-Identifier: Apache-2.0
// The cap on sandbox processes starting at once (issue #17): a Guile start is ~0.3 s of CPU, and 60 clients
// asking at once would be 60 of them competing with everything else. At most `cap` start together; the others
// wait in order and are resumed as a start ends (the process is ready, or it ended before it was). Io thread only.
#pragma once

#include <cstddef>
#include <deque>
#include <functional>

namespace armmon::daemon {

class SandboxStarts {
 public:
  explicit SandboxStarts(int cap) : cap_(cap < 1 ? 1 : cap) {}

  /// A start slot: true, it is the caller's now (release() it when the start ends); false, the caller waits and
  /// resume() is called with a slot held for it when one frees. resume() answers false when it no longer wants
  /// the slot (its session closed, nothing left to evaluate), which then goes to the next in line.
  bool acquire(std::function<bool()> resume);
  /// A start has ended (ready, or the process gone): its slot goes to the first in line that still wants one.
  void release();

  int starting() const { return starting_; }
  std::size_t waiting() const { return waiting_.size(); }

 private:
  int cap_;
  int starting_ = 0;
  std::deque<std::function<bool()>> waiting_;
  bool granting_ = false;
};

}  // namespace armmon::daemon
