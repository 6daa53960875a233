// SPDX-License-Identifier: Apache-2.0
// The cap on sandbox processes starting at once (daemon/server/sandbox_starts.h): the order of the line, a slot
// passed on when its taker no longer wants it, never more than the cap. The end-to-end check is server/starts.
#include "daemon/server/sandbox_starts.h"

#include <catch2/catch.hpp>

#include <vector>

using namespace armmon::daemon;

TEST_CASE("sandbox starts: at most the cap at once, the rest resumed in order as starts end", "[quick][server]") {
  SandboxStarts starts(2);
  std::vector<int> resumed;
  auto waiter = [&](int id, bool wants) {
    return [&resumed, id, wants] {
      if (wants) resumed.push_back(id);
      return wants;
    };
  };
  CHECK(starts.acquire(waiter(1, true)));
  CHECK(starts.acquire(waiter(2, true)));
  CHECK_FALSE(starts.acquire(waiter(3, true)));
  CHECK_FALSE(starts.acquire(waiter(4, false)));  // its session will have closed by its turn
  CHECK_FALSE(starts.acquire(waiter(5, true)));
  CHECK(starts.starting() == 2);
  CHECK(starts.waiting() == 3);
  starts.release();  // 1 is ready: 3's turn
  CHECK(resumed == std::vector<int>{3});
  CHECK(starts.starting() == 2);
  starts.release();  // 2 is ready: 4 no longer wants it, so 5 has it
  CHECK(resumed == std::vector<int>{3, 5});
  CHECK(starts.starting() == 2);
  CHECK(starts.waiting() == 0);
  starts.release();
  starts.release();
  CHECK(starts.starting() == 0);
  CHECK(starts.acquire(waiter(6, true)));  // a free slot, nobody in line: at once
}

TEST_CASE("sandbox starts: a start that fails inside its resume passes the slot on", "[quick][server]") {
  SandboxStarts starts(1);
  std::vector<int> resumed;
  CHECK(starts.acquire([] { return true; }));
  // 2's spawn fails: it releases nothing itself and answers false; 3 then starts.
  CHECK_FALSE(starts.acquire([&] { resumed.push_back(2); return false; }));
  CHECK_FALSE(starts.acquire([&] { resumed.push_back(3); return true; }));
  starts.release();
  CHECK(resumed == std::vector<int>{2, 3});
  CHECK(starts.starting() == 1);
  CHECK(starts.waiting() == 0);
}
