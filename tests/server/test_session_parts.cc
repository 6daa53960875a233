// SPDX-License-Identifier: Apache-2.0
// The parts of a session that need no socket: its replies on their way out, its telemetry schedule, and what its
// sandbox's requests cost.
#include "daemon/server/reply_queue.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "daemon/server/sandbox_process.h"
#include "daemon/server/server_telemetry.h"

using namespace armmon::daemon;

namespace {

std::vector<std::string> drain(ReplyQueue& q) {
  std::vector<std::string> lines;
  while (!q.empty()) {
    lines.push_back(q.front());
    q.pop();
  }
  return lines;
}

}  // namespace

TEST_CASE("untagged replies leave in request order, tagged ones and events at once", "[quick][server]") {
  ReplyQueue q;
  ReplyQueue::Ticket first = q.reserve(std::nullopt);
  ReplyQueue::Ticket tagged = q.reserve(std::string("7"));
  ReplyQueue::Ticket second = q.reserve(std::nullopt);
  CHECK(q.waiting() == 2);
  q.fill(second, "(ok 2)");
  CHECK(q.empty());  // waits for the first
  q.fill(tagged, "(ok t)");
  q.push("(event e)");
  q.fill(first, "(ok 1)");
  CHECK(q.waiting() == 0);
  CHECK(drain(q) == std::vector<std::string>{"(tag 7 (ok t))\n", "(event e)\n", "(ok 1)\n", "(ok 2)\n"});
}

TEST_CASE("the reply queue counts its bytes and keeps each reply on one line", "[quick][server]") {
  ReplyQueue q;
  q.push("(ok \"a\nb\r\")");
  CHECK(q.bytes() == 12);
  CHECK(q.front() == "(ok \"a b \")\n");
  q.push("(ok)");
  CHECK(q.bytes() == 17);
  q.pop();
  CHECK(q.bytes() == 5);
  q.pop();
  CHECK(q.bytes() == 0);
  CHECK(q.empty());
}

TEST_CASE("a telemetry subscription keeps its own beat and starts afresh after a gap", "[quick][server]") {
  using Offer = TelemetrySubscription::Offer;
  TelemetrySubscription sub;
  CHECK_FALSE(sub.active());
  CHECK_FALSE(sub.unsubscribe());
  sub.subscribe(30, 1.000);
  CHECK(sub.active());
  std::vector<int> sent;  // ms of the samples sent, on 1 ms steps
  for (int ms = 1000; ms <= 1100; ++ms) {
    if (sub.offer(ms * 1e-3, false) == Offer::send) sent.push_back(ms);
  }
  CHECK(sent == std::vector<int>{1000, 1034, 1067, 1100});  // 34, 33, 33 ms: 30 Hz over the three
  // A full queue drops what is due (and counts it); the next sample sent starts the beat again.
  CHECK(sub.offer(1.200, true) == Offer::drop);
  CHECK(sub.dropped() == 1);
  CHECK(sub.offer(1.201, false) == Offer::skip);
  CHECK(sub.offer(1.2335, false) == Offer::send);
  CHECK(sub.unsubscribe());
  CHECK_FALSE(sub.active());
}

TEST_CASE("a sandbox's budget charges each request's CPU and stops one past its limits", "[quick][server]") {
  SandboxLimits limits;
  limits.request_seconds = 2;
  limits.client_seconds = 5;
  PeerCpu peer;
  SandboxBudget budget(limits, peer);
  CHECK(budget.remaining() == 5);
  budget.request_started(10.0);
  CHECK(budget.overrun(10.5, false) == nullptr);
  CHECK(std::string(budget.overrun(13.5, false)) == "time-limit");  // past request_seconds + 1 of CPU
  budget.request_ended(11.0);
  CHECK(budget.remaining() == Approx(4));
  budget.request_lost();  // a process that died with its request is charged a whole request
  CHECK(budget.remaining() == Approx(2));
  budget.request_lost();
  CHECK(budget.remaining() == Approx(0).margin(1e-6));  // less the refill of the microseconds since
  CHECK_FALSE(budget.spent());
  budget.request_started(0.0);
  CHECK(budget.overrun(0.5, true) == nullptr);
  CHECK(std::string(budget.overrun(1.5, true)) == "client-time-limit");  // the session's 5 s + 1 s is passed
  budget.request_ended(1.5);
  CHECK(budget.spent());
}

TEST_CASE("a peer's CPU budget is shared by its sessions and refills per hour", "[quick][server]") {
  SandboxLimits limits;
  limits.client_seconds = 10;
  PeerCpu peer;
  SandboxBudget first(limits, peer), second(limits, peer);  // two connections of one peer
  first.request_started(0.0);
  first.request_ended(6.0);
  CHECK(second.remaining() == Approx(4).margin(1e-3));  // a new connection starts where the peer is
  second.request_started(0.0);
  second.request_ended(5.0);
  CHECK(first.spent());
  CHECK(second.spent());
  peer.at -= std::chrono::minutes(36);  // 0.6 h later: 6 s of the 10 s per hour are back
  CHECK(first.remaining() == Approx(5).margin(1e-3));
  peer.at -= std::chrono::hours(10);
  CHECK(second.remaining() == Approx(10));  // never more than the whole budget
}
