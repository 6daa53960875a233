// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/sandbox_starts.h"

#include <utility>

namespace armmon::daemon {

bool SandboxStarts::acquire(std::function<bool()> resume) {
  if (starting_ < cap_ && waiting_.empty()) {
    ++starting_;
    return true;
  }
  waiting_.push_back(std::move(resume));
  return false;
}

void SandboxStarts::release() {
  if (starting_ > 0) --starting_;
  if (granting_) return;  // a resume() inside the loop below released: the loop goes on
  granting_ = true;
  while (starting_ < cap_ && !waiting_.empty()) {
    std::function<bool()> resume = std::move(waiting_.front());
    waiting_.pop_front();
    ++starting_;  // held for it while it runs
    if (!resume()) --starting_;
  }
  granting_ = false;
}

}  // namespace armmon::daemon
