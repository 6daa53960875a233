// SPDX-License-Identifier: Apache-2.0
// A session's sandbox: spawned on its first evaluation, fed one request at a time over the channel, its robot
// calls run on the session's robot thread, watched against its limits, and reaped when it ends.
#include "daemon/server/sandbox_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <vector>

#include "daemon/server/control_token.h"
#include "daemon/server/reply_text.h"
#include "daemon/server/server_impl.h"
#include "daemon/server/server_robot.h"
#include "daemon/server/server_robot_calls.h"
#include "daemon/server/session.h"

extern char** environ;

namespace armmon::daemon {
namespace {

using protocol::ChannelType;
using protocol::quote_string;

}  // namespace

Reaper::~Reaper() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void Reaper::reap(pid_t pid, std::function<void(int)> done) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.emplace_back(pid, std::move(done));
  }
  wake_.notify_all();
}

void Reaper::run() {
  for (;;) {
    std::pair<pid_t, std::function<void(int)>> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    int status = 0;
    while (waitpid(job.first, &status, 0) < 0 && errno == EINTR) {
    }
    if (job.second) asio::post(io_, [done = std::move(job.second), status] { done(status); });
  }
}

void SandboxBudget::request_started(double cpu, double waited) {
  request_cpu_start_ = cpu;
  request_waited_start_ = waited;
  request_wall_start_ = Clock::now();
  robot_wait_ = 0;
}

void SandboxBudget::request_ended(double cpu) { peer_.used += std::max(0.0, cpu - request_cpu_start_); }

const char* SandboxBudget::overrun(double cpu, bool in_robot_call, double waited) const {
  const double used = cpu - request_cpu_start_;
  double wall = seconds_since(request_wall_start_) - robot_wait_ - std::max(0.0, waited - request_waited_start_);
  if (in_robot_call) wall -= seconds_since(robot_since_);
  if (used > limits_.request_seconds + 1.0 || wall > 4 * limits_.request_seconds + 10) return "time-limit";
  if (peer_.used + used > limits_.client_seconds + 1.0) return "client-time-limit";
  return nullptr;
}

// One sandbox process and the daemon's end of its channel. A new one replaces it after it ends; handlers of the
// old one see that they are stale (child != child_).
struct SandboxProcess::Child {
  explicit Child(asio::io_context& io) : channel(io) {}
  ~Child() {
    if (budget) budget->release(reserved);  // after it was reaped (the reaper's handler holds it till then)
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  MemoryBudget* budget = nullptr;
  std::size_t reserved = 0;  // bytes of the sandboxes' memory budget
  bool retiring = false;     // out of memory: killed once its last reply is out, takes no more requests
  pid_t pid = -1;
  local_stream::socket channel;
  protocol::ChannelDecoder decoder{std::size_t{1} << 20};
  std::array<char, 65536> buffer{};
  std::deque<std::string> out;
  bool writing = false;
  bool ready = false;
  bool holds_start = false;  // one of the server's start slots, until ready or ended
  bool ended = false;        // the channel closed: waiting for the reaper
  std::string kill_reason;  // set when the daemon killed it: time-limit, closed, shutdown, protocol
  clockid_t cpu_clock{};
  bool has_cpu_clock = false;

  double cpu_seconds() const {
    if (!has_cpu_clock) return 0;
    timespec ts{};
    if (clock_gettime(cpu_clock, &ts) != 0) return 0;
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
  }
  // How long its main thread (the one that evaluates) has waited on a run queue, s: /proc/PID/schedstat's second
  // field. 0 when it cannot be read.
  double waited_seconds() const {
    char path[40];
    std::snprintf(path, sizeof path, "/proc/%d/schedstat", static_cast<int>(pid));
    std::FILE* f = std::fopen(path, "r");
    if (!f) return 0;
    unsigned long long running = 0, waiting = 0;
    const int n = std::fscanf(f, "%llu %llu", &running, &waiting);
    std::fclose(f);
    return n == 2 ? static_cast<double>(waiting) * 1e-9 : 0;
  }
  void kill_now(const std::string& reason) {
    if (kill_reason.empty()) kill_reason = reason;
    if (pid > 0) ::kill(pid, SIGKILL);
  }
};

SandboxProcess::SandboxProcess(Server::Impl& server, Session& session, ControlSeat& seat, PeerCpu& peer)
    : server_(server), session_(session), seat_(seat), budget_(server.options.sandbox, peer), watchdog_(server.io) {}

SandboxProcess::~SandboxProcess() = default;

void SandboxProcess::submit(std::string text, ReplyQueue::Ticket ticket) {
  queued_bytes_ += text.size();
  jobs_.push_back(Job{next_job_++, std::move(text), std::move(ticket)});
  pump();
}

void SandboxProcess::kill(const std::string& reason) {
  if (child_) child_->kill_now(reason);
}

std::unique_ptr<RobotExecutor> SandboxProcess::close() {
  watchdog_.cancel();
  if (child_) {
    start_ended(*child_);
    child_->kill_now("closed");
    boost::system::error_code ignored;
    child_->channel.close(ignored);
  }
  if (executor_) executor_->stop();
  return std::move(executor_);
}

void SandboxProcess::stop_robot() {
  if (executor_) executor_->stop();
}

void SandboxProcess::join_robot() { executor_.reset(); }

void SandboxProcess::wait_exit() {
  if (child_ && child_->pid > 0 && !child_->ended) {
    int status = 0;
    waitpid(child_->pid, &status, 0);
    child_->ended = true;
  }
}

void SandboxProcess::fail_first(std::string reply) {
  Job job = std::move(jobs_.front());
  jobs_.pop_front();
  queued_bytes_ -= job.text.size();
  session_.reply(job.ticket, std::move(reply));
}

void SandboxProcess::pump() {
  // A client that does not read its replies gets no more evaluated: what the daemon holds for it stays bounded.
  if (session_.closed() || in_flight_ || jobs_.empty() || session_.replies_full()) return;
  if (!child_ && take_start_slot()) {
    spawn();
    if (child_) {
      child_->holds_start = true;
    } else {
      server_.starts.release();
    }
  }
  if (!child_ || !child_->ready || child_->retiring) return;
  in_flight_ = std::move(jobs_.front());
  jobs_.pop_front();
  queued_bytes_ -= in_flight_->text.size();
  budget_.request_started(child_->cpu_seconds(), child_->waited_seconds());
  write(protocol::encode_frame(ChannelType::eval, in_flight_->id, in_flight_->text));
  arm_watchdog();
}

// The cap on sandboxes starting at once (sandbox_starts.h): true when this session may start its process now;
// else it waits in line (once) and resume_start runs when a slot is its.
bool SandboxProcess::take_start_slot() {
  if (start_queued_) return false;
  std::weak_ptr<Session> weak = session_.weak_from_this();
  if (server_.starts.acquire([this, weak] { return resume_start(weak); })) return true;
  start_queued_ = true;
  return false;
}

// A start slot came free for this session: its process starts, if it still wants one.
bool SandboxProcess::resume_start(const std::weak_ptr<Session>& weak) {
  auto self = weak.lock();
  if (!self) return false;
  start_queued_ = false;
  if (session_.closed() || child_ || in_flight_ || jobs_.empty()) return false;
  spawn();
  if (!child_) return false;  // it failed: its request has the error, the slot goes on
  child_->holds_start = true;
  return true;
}

// The process is ready, or ended before it was: its slot goes to the next in line.
void SandboxProcess::start_ended(Child& child) {
  if (!child.holds_start) return;
  child.holds_start = false;
  server_.starts.release();
}

void SandboxProcess::spawn() {
  const SandboxLimits& limits = server_.options.sandbox;
  const double remaining = budget_.remaining();
  if (remaining <= 0) {
    fail_first(error_reply("client-time-limit", "this client has used its CPU time; closing the connection"));
    return session_.close_after_flush();
  }
  if (!reserve_memory()) return;
  int fds[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
    server_.memory.release(limits.client_bytes);
    return fail_first(error_reply("server-busy", "could not start a sandbox process"));
  }
  auto fmt = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  std::vector<std::string> args = {server_.options.executable, "serve", "--worker", "3",
                                   "--request-seconds", fmt(limits.request_seconds),
                                   "--request-mib", std::to_string(limits.request_bytes >> 20),
                                   "--client-mib", std::to_string(limits.client_bytes >> 20),
                                   "--client-seconds", fmt(std::max(1.0, remaining))};
  if (server_.options.sandbox_stderr) {
    args.push_back("--sandbox-stderr");
    args.push_back("yes");
  }
  if (limits.scoring) {
    args.push_back("--scoring");
    args.push_back("yes");
  }
  if (limits.identity.drop) {  // the daemon is root: the process becomes the sandbox user (sandbox_wall.h)
    args.push_back("--sandbox-identity");
    args.push_back(std::to_string(limits.identity.uid) + ":" + std::to_string(limits.identity.gid) + ":" +
                   std::to_string(limits.identity.nproc_headroom));
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  if (!server_.options.sandbox_stderr) posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  int child_end = fds[1];
  if (child_end == 3) {
    child_end = fcntl(fds[1], F_DUPFD_CLOEXEC, 10);
    ::close(fds[1]);
    fds[1] = child_end;
  }
  posix_spawn_file_actions_adddup2(&actions, child_end, 3);
  posix_spawn_file_actions_addclosefrom_np(&actions, 4);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGCHLD, SIGPROF, SIGPIPE, SIGALRM}) sigaddset(&defaults, s);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, server_.options.executable.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    server_.memory.release(limits.client_bytes);
    return fail_first(error_reply("server-busy", "could not start a sandbox process"));
  }
  ++server_.workers_started;
  child_ = std::make_shared<Child>(server_.io);
  child_->budget = &server_.memory;
  child_->reserved = limits.client_bytes;
  server_.memory.adopt(pid);
  server_.cpu_group.adopt(pid);
  child_->pid = pid;
  child_->channel.assign(local_stream(), fds[0]);
  child_->has_cpu_clock = clock_getcpuclockid(pid, &child_->cpu_clock) == 0;
  read();
}

void SandboxProcess::read() {
  auto child = child_;
  auto self = session_.shared_from_this();  // the session, and so this, outlives the read
  child->channel.async_read_some(asio::buffer(child->buffer), [this, self, child](const boost::system::error_code& ec,
                                                                                  std::size_t n) {
    if (child != child_ || child->ended) return;
    if (ec) return ended();
    child->decoder.feed(std::string_view(child->buffer.data(), n));
    while (auto frame = child->decoder.next()) {
      on_frame(std::move(*frame));
      if (child != child_ || child->ended || session_.closed()) return;
    }
    if (child->decoder.bad()) {
      child->kill_now("protocol");
      return ended();
    }
    read();
  });
}

void SandboxProcess::write(std::string frame) {
  child_->out.push_back(std::move(frame));
  if (!child_->writing) do_write();
}

void SandboxProcess::do_write() {
  auto child = child_;
  if (!child || child->out.empty()) {
    if (child) child->writing = false;
    return;
  }
  child->writing = true;
  auto self = session_.shared_from_this();
  asio::async_write(child->channel, asio::buffer(child->out.front()),
                    [this, self, child](const boost::system::error_code& ec, std::size_t) {
                      if (child != child_) return;
                      if (ec) {
                        child->writing = false;
                        return;  // the read side sees the end
                      }
                      child->out.pop_front();
                      do_write();
                    });
}

void SandboxProcess::on_frame(protocol::ChannelFrame frame) {
  switch (frame.type) {
    case ChannelType::ready:
      child_->ready = true;
      start_ended(*child_);
      return pump();
    case ChannelType::result: {
      if (!in_flight_ || frame.id != in_flight_->id) {
        child_->kill_now("protocol");
        return ended();
      }
      budget_.request_ended(child_->cpu_seconds());
      watchdog_.cancel();
      Job job = std::move(*in_flight_);
      in_flight_.reset();
      replace_if_out_of_memory(frame.payload);
      session_.reply(job.ticket, std::move(frame.payload));
      if (budget_.spent()) {
        session_.event(error_reply("client-time-limit", "this client has used its CPU time; closing the connection"));
        return session_.close_after_flush();
      }
      return pump();
    }
    case ChannelType::call:
      return robot_call(frame.id, frame.payload);
    default:
      child_->kill_now("protocol");
      return ended();
  }
}

void SandboxProcess::robot_call(std::uint64_t seq, const std::string& text) {
  auto answer = [this](std::uint64_t n, std::string reply) {
    write(protocol::encode_frame(ChannelType::answer, n, reply));
  };
  if (seat_.call_running() || !in_flight_) {
    child_->kill_now("protocol");
    return ended();
  }
  const auto view = protocol::parse_sexp(text);
  const RobotCallInfo* info = view ? find_robot_call(view->head()) : nullptr;
  if (!info) return answer(seq, error_reply("bad-call", "not a robot procedure the sandbox may call"));
  // Whatever the sandbox process sends: the truth only to a server started for scoring.
  if (info->is_truth && !server_.options.sandbox.scoring) {
    return answer(seq, error_reply("bad-call", "ground truth is for scoring: the server was not started with --scoring yes"));
  }
  if (info->is_motion && session_.input_closed()) {
    // Like the motion the half-close stopped: the client may be gone, and no one would be there to stop it.
    return answer(seq, error_reply("half-closed", "the client shut its sending side: no motion starts for it"));
  }
  if (info->needs_control) {
    const std::string error = seat_.take();
    if (!error.empty()) return answer(seq, error);
  }
  if (!executor_) executor_ = std::make_unique<RobotExecutor>();
  const bool motion = info->is_motion;
  const std::uint64_t motion_id = seat_.call_started(motion);
  budget_.robot_call_started();
  std::weak_ptr<Session> weak = session_.weak_from_this();
  Server::Impl* server = &server_;
  executor_->submit(text, motion_id, [this, weak, server, seq, motion](std::string reply) {
    // On the robot thread: the rest on the io thread.
    asio::post(server->io, [this, weak, server, seq, motion, reply = std::move(reply)]() mutable {
      auto self = weak.lock();
      if (!self || session_.closed()) {
        if (motion) server->control.abandoned_motion_ended();
        return;
      }
      seat_.call_ended();
      budget_.robot_call_ended();
      if (child_ && !child_->ended) write(protocol::encode_frame(ChannelType::answer, seq, reply));
    });
  });
}

void SandboxProcess::arm_watchdog() {
  watchdog_.expires_after(std::chrono::milliseconds(100));
  std::weak_ptr<Session> weak = session_.weak_from_this();
  watchdog_.async_wait([this, weak](const boost::system::error_code& ec) {
    auto self = weak.lock();
    if (ec || !self || session_.closed() || !in_flight_ || !child_) return;
    const double waited = child_->waited_seconds();
    if (const char* reason = budget_.overrun(child_->cpu_seconds(), seat_.call_running(), waited)) {
      child_->kill_now(reason);
      return;
    }
    arm_watchdog();
  });
}

void SandboxProcess::ended() {
  auto child = child_;
  if (!child || child->ended) return;
  child->ended = true;
  start_ended(*child);
  // A motion it asked for is still running on the robot thread: nobody waits for it any more, so the arm stops.
  if (!session_.closed()) seat_.lose_motion();
  watchdog_.cancel();
  boost::system::error_code ignored;
  child->channel.close(ignored);
  std::weak_ptr<Session> weak = session_.weak_from_this();
  server_.reaper.reap(child->pid, [this, weak, child](int status) {
    if (auto self = weak.lock()) exited(child, status);
  });
}

void SandboxProcess::exited(const std::shared_ptr<Child>& child, int status) {
  if (child != child_) return;
  child_.reset();
  if (session_.closed()) return;
  std::string reply;
  bool close_client = false;
  const std::string lost = "; this session's definitions are lost";
  if (child->kill_reason == "out-of-memory" && !in_flight_) {
    return pump();  // its reply said so already; the next request starts a fresh one
  } else if (child->kill_reason == "time-limit") {
    reply = error_reply("time-limit", "the request ran past its CPU time in a single step and its sandbox was "
                                      "stopped" + lost);
  } else if (child->kill_reason == "client-time-limit" || (WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU)) {
    reply = error_reply("client-time-limit", "this client has used its CPU time; closing the connection");
    close_client = true;
  } else if (WIFSIGNALED(status)) {
    reply = error_reply("sandbox-crashed", std::string("the sandbox process ended on signal ") +
                                               std::to_string(WTERMSIG(status)) + lost);
  } else {
    reply = error_reply("sandbox-crashed", "the sandbox process exited with status " +
                                               std::to_string(WEXITSTATUS(status)) + lost);
  }
  if (!child->ready && !jobs_.empty()) {
    // It never came up: fail the request that asked for it instead of starting another.
    fail_first(error_reply("sandbox-failed", "the sandbox process did not start"));
  }
  if (in_flight_) {
    budget_.request_lost();
    Job job = std::move(*in_flight_);
    in_flight_.reset();
    session_.reply(job.ticket, reply);
  } else {
    session_.event("(event sandbox-ended " + quote_string(reply) + ")");
  }
  if (close_client) return session_.close_after_flush();
  pump();
}

// --- budgets: the sandboxes' memory, a sandbox out of memory ---

bool SandboxProcess::reserve_memory() {
  const std::size_t bytes = server_.options.sandbox.client_bytes;
  if (server_.memory.reserve(bytes)) return true;
  fail_first(error_reply("sandbox-budget",
                         "the sandboxes' memory budget is spent (" + std::to_string(server_.memory.live()) +
                             " sandboxes hold " + std::to_string(server_.memory.reserved() >> 20) + " of " +
                             std::to_string(server_.memory.budget() >> 20) + " MiB; this one needs " +
                             std::to_string(bytes >> 20) + "); try again when other clients have left"));
  return false;
}

bool SandboxProcess::replace_if_out_of_memory(std::string& reply) {
  if (reply.rfind("(error out-of-memory ", 0) != 0 || !child_) return false;
  // Guile's heap stays full after an out-of-memory error: every later request would fail the same way.
  child_->retiring = true;
  child_->kill_now("out-of-memory");
  reply = error_reply("out-of-memory", "the sandbox reached its memory limit (--client-mib " +
                                           std::to_string(server_.options.sandbox.client_bytes >> 20) +
                                           ") and was replaced by a fresh one; this session's definitions are lost");
  return true;
}

}  // namespace armmon::daemon
