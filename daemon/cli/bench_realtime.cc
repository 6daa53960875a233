// SPDX-License-Identifier: Apache-2.0
#include "daemon/cli/bench_realtime.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "daemon/cli/loopback_socket.h"
#include "daemon/cli/command_line.h"
#include "daemon/cli/view_probe.h"
#include "daemon/control/realtime.h"
#include "daemon/control/timing.h"
#include "daemon/control/timing_options.h"

// Each measurement starts its own daemon, `armmon serve --port 0 --pace realtime --timing T`, as a user would, so
// what is measured is the daemon's own control thread (its SCHED_FIFO request, its memory lock, its io thread and
// sandboxes beside it). The load is one client moving the arm back and forth without pause and N clients of one
// kind: `mixed`, the server benchmark's (tests/e2e/serve/bench_server.py), each looping over (status), (tool-pose)
// and (+ 1 2), the last two in its own sandbox process; `busy`, each sandbox spinning the CPU in a Scheme loop
// without pause (issue #17's 60 busy clients); `start`, each client connecting, asking (+ 1 2) (which starts a
// sandbox) and disconnecting, over and over, from the window's first instant (issue #17's sandboxes starting at
// once). A fresh client's first (+ 1 2) is timed once, a quarter into each window. The baseline is a thread of this process at the same SCHED_FIFO priority,
// sleeping to absolute 1 ms deadlines (clock_nanosleep, TIMER_ABSTIME) over the same window: what this machine
// allows any thread, whatever armmon does.

namespace armmon::daemon {

const char* const kRealtimeBenchUsage =
    "usage: armmon bench --realtime [--load N] [--load-kind K] [--seconds S] [--timing LIST] [--rt-priority N]\n"
    "                               [--alter-period MS] [--sensor-period MS] [--sensor-delay MS]\n"
    "                               [--view-clients LIST]\n"
    "  Cycle lateness of the daemon's control thread (how late each controller cycle and each physics step\n"
    "  started against its absolute deadline: p50, p99, max), idle and under load, beside a bare clock_nanosleep\n"
    "  loop at the same priority run alongside (the machine's baseline); prints whether real-time scheduling was\n"
    "  granted, and the machine. Each measurement starts its own `armmon serve` at realtime pace.\n"
    "  --load N          clients of the loaded run (plus one moving the arm); 0: idle only        [32]\n"
    "  --load-kind K     mixed: (status) (tool-pose) (+ 1 2) in a loop; busy: each sandbox spins the CPU;\n"
    "                    start: connect, (+ 1 2), disconnect, in a loop (a sandbox start each)     [mixed]\n"
    "  --seconds S       measured window of each run                                            [10]\n"
    "  --timing LIST     profiles measured, comma-separated (modern: 1 ms cycles, paper: 28 ms)  [modern,paper]\n"
    "  --rt-priority N   SCHED_FIFO priority of the daemon's control thread and the baseline; 0: none   [80]\n"
    "  --alter-period MS, --sensor-period MS, --sensor-delay MS   laid over every profile (docs/timing.md)\n"
    "  --view-clients LIST  each run again per count, comma-separated (0,1,5): the daemon with its view\n"
    "                    (--view 0) and that many scripted WebSocket clients counting frames (docs/view.md) [no view]\n"
    "  --daemon PATH     the armmon whose `serve` is measured (another build's, to compare)       [this one]";

namespace {

struct Stats {
  std::uint64_t count = 0;
  double p50 = 0, p99 = 0, max = 0;  // s
  bool valid = false;
};

struct Options {
  int load = 32;
  std::string load_kind = "mixed";
  double seconds = 10;
  std::vector<std::string> timings{"modern", "paper"};
  int priority = 80;
  std::vector<std::string> timing_settings;  // --alter-period MS etc., passed to every daemon
  std::string daemon;                        // the armmon run as `serve`; empty: this program
  TimingOverrides overrides;
  std::vector<int> view_clients;             // --view-clients; empty: the daemon runs without its view
};

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument(message); }

Options parse(const std::vector<std::string>& args) {
  Options o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) fail(a + " needs a value");
      return args[++i];
    };
    auto number = [&](double lo, double hi) {
      const std::string text = value();
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
        char range[64];
        std::snprintf(range, sizeof range, "a number from %g to %g", lo, hi);
        fail(a + ": expected " + range + ", got '" + text + "'");
      }
      return v;
    };
    if (a == "--load") {
      const double n = number(0, 256);
      if (n != std::floor(n)) fail("--load: expected a whole number of clients");
      o.load = static_cast<int>(n);
    } else if (a == "--load-kind") {
      o.load_kind = value();
      if (o.load_kind != "mixed" && o.load_kind != "busy" && o.load_kind != "start") {
        fail("--load-kind: expected mixed, busy or start, got '" + o.load_kind + "'");
      }
    } else if (a == "--daemon") {
      o.daemon = value();
      if (::access(o.daemon.c_str(), X_OK) != 0) fail("--daemon: cannot run '" + o.daemon + "'");
    } else if (a == "--seconds") {
      o.seconds = number(0.1, 3600);
    } else if (a == "--rt-priority") {
      const double n = number(0, 99);
      if (n != std::floor(n)) fail("--rt-priority: expected a whole number from 0 to 99");
      o.priority = static_cast<int>(n);
    } else if (a == "--timing") {
      const std::string list = value();
      o.timings.clear();
      std::size_t from = 0;
      while (from <= list.size()) {
        const std::size_t comma = std::min(list.find(',', from), list.size());
        const std::string name = list.substr(from, comma - from);
        if (!timing_by_name(name)) fail("--timing: expected profiles paper, ideal or modern, comma-separated, got '" + list + "'");
        o.timings.push_back(name);
        from = comma + 1;
      }
    } else if (a == "--alter-period" || a == "--sensor-period" || a == "--sensor-delay") {
      const std::string text = value();
      (a == "--alter-period" ? o.overrides.alter_period
                             : a == "--sensor-period" ? o.overrides.sensor_period : o.overrides.sensor_delay) =
          parse_timing_ms(a, text);
      o.timing_settings.insert(o.timing_settings.end(), {a, text});
    } else if (a == "--view-clients") {
      const std::string list = value();
      o.view_clients.clear();
      std::size_t from = 0;
      while (from <= list.size()) {
        const std::size_t comma = std::min(list.find(',', from), list.size());
        const std::string n = list.substr(from, comma - from);
        char* end = nullptr;
        const long v = std::strtol(n.c_str(), &end, 10);
        // The view serves at most 16 clients (docs/view.md).
        if (n.empty() || *end != '\0' || v < 0 || v > 16) {
          fail("--view-clients: expected counts from 0 to 16, comma-separated, got '" + list + "'");
        }
        o.view_clients.push_back(static_cast<int>(v));
        from = comma + 1;
      }
    } else {
      fail("unknown argument " + a + did_you_mean(a, {"--load", "--load-kind", "--daemon", "--seconds", "--timing", "--rt-priority",
                                                      "--alter-period", "--sensor-period", "--sensor-delay",
                                                      "--view-clients"}));
    }
  }
  for (const std::string& name : o.timings) {
    const std::string error = timing_error(with_overrides(*timing_by_name(name), o.overrides));
    if (!error.empty()) fail(error + " (timing " + name + ")");
  }
  return o;
}

std::string self_exe() {
  char path[4096];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof path - 1);
  if (n <= 0) throw std::runtime_error("cannot find this program (/proc/self/exe)");
  return std::string(path, static_cast<std::size_t>(n));
}

// --- a blocking client, one request at a time (docs/protocol.md) ---
class Connection {
 public:
  explicit Connection(int port) {
    fd_ = connect_loopback(port, 120, "daemon");
    int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~Connection() { ::close(fd_); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  void shutdown() { ::shutdown(fd_, SHUT_RDWR); }

  /// The reply to request ("" when the connection ended); event lines are skipped.
  std::string request(const std::string& text) {
    const std::string line = text + "\n";
    std::size_t sent = 0;
    while (sent < line.size()) {
      const ssize_t n = ::send(fd_, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return "";
      sent += static_cast<std::size_t>(n);
    }
    for (;;) {
      const std::string reply = read_line();
      if (reply.rfind("(event ", 0) != 0) return reply;
    }
  }

 private:
  std::string read_line() {
    for (;;) {
      const auto newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        std::string line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return line;
      }
      char chunk[4096];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  int fd_ = -1;
  std::string buffer_;
};

// --- the daemon, as a child process ---
class Daemon {
 public:
  Daemon(const std::string& program, const std::string& timing, const std::vector<std::string>& timing_settings,
         int priority, int max_clients, bool view) {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
    const std::string exe = program.empty() ? self_exe() : program;
    const std::vector<std::string> argv_text = {exe, "serve", "--port", "0", "--pace", "realtime", "--timing", timing,
                                                "--rt-priority", std::to_string(priority), "--max-clients",
                                                std::to_string(max_clients),
                                                // 60 sandboxes of 128 MiB fit the default memory budget (3/4 of
                                                // the RAM) of a small machine; 512 MiB each would not
                                                "--client-mib", "128"};
    std::vector<std::string> all = argv_text;
    all.insert(all.end(), timing_settings.begin(), timing_settings.end());
    if (view) all.insert(all.end(), {"--view", "0"});
    // The daemon's stderr goes to a file, shown only when it fails to start ("armmon: stopped" would clutter).
    std::FILE* errors = std::tmpfile();
    errors_ = errors;
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork: " + std::string(std::strerror(errno)));
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      if (errors) ::dup2(::fileno(errors), 2);
      ::close(out[0]);
      ::close(out[1]);
      std::vector<char*> argv;
      for (const auto& a : all) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    out_ = ::fdopen(out[0], "r");
    char line[512];
    while (std::fgets(line, sizeof line, out_)) {
      const char* at = std::strstr(line, "listening on ");
      if (!at) continue;
      const char* colon = std::strrchr(at, ':');
      if (colon) port_ = std::atoi(colon + 1);
      break;
    }
    // serve prints the view's address after the protocol's: "view on http://127.0.0.1:PORT/"
    while (view && port_ > 0 && std::fgets(line, sizeof line, out_)) {
      const char* at = std::strstr(line, "view on http://");
      if (!at) continue;
      const char* colon = std::strrchr(at, ':');
      if (colon) view_port_ = std::atoi(colon + 1);
      break;
    }
    if (view && view_port_ <= 0) port_ = 0;
    if (port_ <= 0) {
      if (pid_ > 0) ::waitpid(pid_, nullptr, 0);  // it printed no port: it has ended, or ends on its own
      pid_ = -1;
      std::string said;
      if (errors_) {
        std::rewind(errors_);
        char buffer[1024];
        while (std::fgets(buffer, sizeof buffer, errors_)) said += buffer;
      }
      stop();
      throw std::runtime_error("the daemon did not start (armmon serve printed no port)" +
                               (said.empty() ? std::string() : ": " + said.substr(0, said.find('\n'))));
    }
  }
  ~Daemon() { stop(); }
  int port() const { return port_; }
  int view_port() const { return view_port_; }
  /// Why it is gone, if it is: its exit status or signal and the last line it wrote on stderr; "" while it runs.
  std::string ended() {
    int status = 0;
    if (pid_ <= 0 || ::waitpid(pid_, &status, WNOHANG) != pid_) return "";
    pid_ = -1;
    std::string last, line;
    if (errors_) {
      std::rewind(errors_);
      char buffer[1024];
      while (std::fgets(buffer, sizeof buffer, errors_)) {
        line = buffer;
        if (!line.empty() && line != "\n") last = line.substr(0, line.find('\n'));
      }
    }
    const std::string how = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                                                : "exit " + std::to_string(WEXITSTATUS(status));
    return how + (last.empty() ? std::string() : ": " + last);
  }
  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
    if (out_) {
      std::fclose(out_);
      out_ = nullptr;
    }
    if (errors_) {
      std::fclose(errors_);
      errors_ = nullptr;
    }
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  FILE* errors_ = nullptr;
  int port_ = 0;
  int view_port_ = 0;
};

// (name . ((count . N) (p50 . S) (p99 . S) (max . S))) out of a (server-stats) reply.
Stats lateness_from(const std::string& reply, const std::string& name) {
  Stats s;
  const auto at = reply.find("(" + name + " . ");
  if (at == std::string::npos) return s;
  auto field = [&](const char* key) {
    const auto k = reply.find(std::string("(") + key + " . ", at);
    return k == std::string::npos ? 0.0 : std::strtod(reply.c_str() + k + std::strlen(key) + 4, nullptr);
  };
  s.count = static_cast<std::uint64_t>(field("count"));
  s.p50 = field("p50");
  s.p99 = field("p99");
  s.max = field("max");
  s.valid = true;
  return s;
}

std::string string_field(const std::string& reply, const std::string& name) {
  const auto at = reply.find("(" + name + " . \"");
  if (at == std::string::npos) return "unknown";
  const auto start = at + name.size() + 5;
  return reply.substr(start, reply.find('"', start) - start);
}

// --- the baseline: a bare absolute-deadline loop at the daemon's priority ---
struct Baseline {
  std::vector<double> late;  // s, sized before the loop
  RealtimeGrant grant;
};

void baseline_loop(Baseline* b, int priority, double seconds, const std::atomic<bool>* stop) {
  constexpr std::int64_t kPeriod = 1'000'000;  // ns: the daemon's physics step
  b->late.reserve(static_cast<std::size_t>(seconds * 1e3) + 16);
  if (priority > 0) {
    sched_param p{};
    p.sched_priority = priority;
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    b->grant.priority = priority;
    b->grant.fifo = error == 0;
    if (error) b->grant.refusal = std::strerror(error);
  }
  const std::int64_t start = monotonic_ns();
  const auto steps = static_cast<std::int64_t>(seconds * 1e3);
  for (std::int64_t k = 1; k <= steps && !stop->load(std::memory_order_relaxed); ++k) {
    const std::int64_t due = start + k * kPeriod;
    sleep_until_ns(due);
    if (b->late.size() < b->late.capacity()) b->late.push_back(static_cast<double>(monotonic_ns() - due) * 1e-9);
  }
}

Stats stats_of(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(f * v.size())) - 1)]; };
  s.count = v.size();
  s.p50 = q(0.5);
  s.p99 = q(0.99);
  s.max = v.back();
  s.valid = true;
  return s;
}

// --- the load ---
struct Load {
  std::atomic<bool> stop{false};
  std::atomic<int> ready{0};
  std::atomic<std::uint64_t> requests{0}, moves{0}, errors{0};
  std::vector<std::thread> threads;
  std::vector<std::unique_ptr<Connection>> connections;
  std::mutex mutex;
  std::string first_error;  // the first error reply, to say what went wrong

  void error(const std::string& reply) {
    if (stop.load()) return;  // the window is over: the connections are being shut
    errors.fetch_add(1);
    const std::lock_guard<std::mutex> lock(mutex);
    if (first_error.empty()) first_error = reply.empty() ? "(the connection ended)" : reply.substr(0, 200);
  }
};

// A client that sends its requests round and round, the next as soon as the reply comes. The mixed load's are the
// server's own, a robot call and a sandbox evaluation. The busy load's spins the sandbox's CPU for ~10 ms (5000
// turns of a Scheme loop through the sandbox's checked arithmetic), so the sandbox is always runnable; short, so
// that even a sandbox starved by a loaded machine stays inside the daemon's wall-clock backstop (18 s: a build
// before its run-queue correction killed longer requests there).
const std::vector<const char*> kMixedRequests = {"(status)", "(tool-pose)", "(+ 1 2)"};
const std::vector<const char*> kBusyRequests = {"(let spin ((i 0)) (if (< i 5000) (spin (+ i 1)) i))"};

void load_client(Load* load, Connection* c, const std::vector<const char*>* requests) {
  bool counted = false;
  while (!load->stop.load(std::memory_order_relaxed)) {
    for (const char* request : *requests) {
      const std::string reply = c->request(request);
      if (reply.rfind("(ok", 0) != 0) {
        load->error(reply);
        return;
      }
      load->requests.fetch_add(1, std::memory_order_relaxed);
    }
    if (!counted) {
      counted = true;  // its sandbox has started
      load->ready.fetch_add(1);
    }
  }
}

// A sandbox start per turn: a new connection's first evaluation starts its sandbox process.
void start_client(Load* load, int port) {
  while (!load->stop.load(std::memory_order_relaxed)) {
    try {
      Connection c(port);
      const std::string reply = c.request("(+ 1 2)");
      if (reply != "(ok 3)") {
        load->error(reply);
        return;
      }
      load->requests.fetch_add(1, std::memory_order_relaxed);
    } catch (const std::exception& e) {
      load->error(e.what());
      return;
    }
  }
}

// Seconds from connecting to the reply of a new client's first (+ 1 2) (its sandbox's start); < 0 on an error.
double fresh_client_seconds(int port) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    Connection c(port);
    if (c.request("(+ 1 2)") != "(ok 3)") return -1;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } catch (const std::exception&) {
    return -1;
  }
}

void mover(Load* load, Connection* c) {
  const char* moves[] = {"(move-joints #(0 60 -150 0 -30 0))", "(move-joints #(0 45 -180 0 -45 0))"};
  for (std::uint64_t i = 0; !load->stop.load(std::memory_order_relaxed); ++i) {
    const std::string reply = c->request(moves[i % 2]);
    if (reply.rfind("(ok", 0) != 0) {
      load->error(reply);
      return;
    }
    load->moves.fetch_add(1, std::memory_order_relaxed);
  }
}

struct Row {
  std::string timing;
  double alter_period_ms = 0;
  int load = 0;
  std::string kind;
  double fresh = -1;  // s: a new client's first (+ 1 2), a quarter into the window
  std::uint64_t started = 0;  // sandboxes the daemon started in the window
  Stats cycles, steps, baseline;
  std::string daemon_rt, baseline_rt;
  std::uint64_t overruns = 0, requests = 0, moves = 0, errors = 0;
  std::string first_error;
  int view = -1;               // view clients; -1: the daemon ran without its view
  std::vector<double> view_fps;  // frames/s each view client received over the window
  std::string view_error;        // a view client that stopped reading, and why
};

Row measure(const Options& o, const std::string& timing, int clients, int view_clients) {
  Row row;
  row.timing = timing;
  const TimingSettings clocks = with_overrides(*timing_by_name(timing), o.overrides);
  row.timing = clocks.name;
  row.alter_period_ms = clocks.alter_period * 1e3;
  row.load = clients;
  row.kind = clients > 0 ? o.load_kind : "idle";
  const bool starts = clients > 0 && o.load_kind == "start";
  // A start client's next connection may arrive before the daemon has seen its last one close.
  Daemon daemon(o.daemon, timing, o.timing_settings, o.priority, (starts ? 2 * clients : clients) + 8,
                view_clients >= 0);
  Connection probe(daemon.port());
  row.view = view_clients;
  std::vector<std::unique_ptr<ViewProbe>> viewers;
  for (int k = 0; k < view_clients; ++k) viewers.push_back(std::make_unique<ViewProbe>(daemon.view_port()));
  Load load;
  if (clients > 0) {
    const int held = starts ? 0 : clients;  // start clients open their own connections, one per turn
    for (int k = 0; k <= held; ++k) load.connections.push_back(std::make_unique<Connection>(daemon.port()));
    load.threads.emplace_back(mover, &load, load.connections[0].get());
    for (int k = 1; k <= held; ++k) {
      load.threads.emplace_back(load_client, &load, load.connections[k].get(),
                                o.load_kind == "busy" ? &kBusyRequests : &kMixedRequests);
    }
    if (starts) load.ready.store(clients);  // nothing to wait for: the storm begins with the window
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (load.ready.load() < clients && load.errors.load() == 0 && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // and the arm is moving (the mover's first move has started)
    while (probe.request("(status)").find("(in-motion . #t)") == std::string::npos && load.errors.load() == 0 &&
           std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  } else {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the daemon settles
  }
  const std::string before = probe.request("(server-stats reset)");
  std::vector<std::uint64_t> frames_before;
  for (const auto& v : viewers) frames_before.push_back(v->frames());
  const auto window_start = std::chrono::steady_clock::now();
  Baseline baseline;
  std::atomic<bool> stop_baseline{false};
  std::thread base(baseline_loop, &baseline, o.priority, o.seconds, &stop_baseline);
  if (starts) {
    for (int k = 0; k < clients; ++k) load.threads.emplace_back(start_client, &load, daemon.port());
  }
  std::thread fresh([&row, &o, port = daemon.port()] {
    std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds / 4));
    row.fresh = fresh_client_seconds(port);
  });
  base.join();  // the window: the baseline's own o.seconds of 1 ms deadlines
  const std::string stats = probe.request("(server-stats)");
  const double window = std::chrono::duration<double>(std::chrono::steady_clock::now() - window_start).count();
  for (std::size_t k = 0; k < viewers.size(); ++k) {
    row.view_fps.push_back(static_cast<double>(viewers[k]->frames() - frames_before[k]) / window);
    if (row.view_error.empty() && !viewers[k]->error().empty()) row.view_error = viewers[k]->error();
  }
  viewers.clear();
  fresh.join();
  if (stats.rfind("(ok", 0) != 0) {
    load.stop.store(true);
    for (auto& c : load.connections) c->shutdown();
    for (auto& t : load.threads) t.join();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const std::string why = daemon.ended();
    throw std::runtime_error("the daemon did not answer (server-stats)" + (why.empty() ? std::string() : ": it ended, " + why));
  }
  row.requests = load.requests.load();
  row.moves = load.moves.load();
  load.stop.store(true);
  for (auto& c : load.connections) c->shutdown();
  for (auto& t : load.threads) t.join();
  row.errors = load.errors.load();
  row.first_error = load.first_error;
  row.cycles = lateness_from(stats, "cycle-lateness");
  row.steps = lateness_from(stats, "step-lateness");
  row.daemon_rt = string_field(stats, "realtime");
  const auto over = stats.find("(overruns . ");
  if (over != std::string::npos) row.overruns = std::strtoull(stats.c_str() + over + 12, nullptr, 10);
  row.baseline = stats_of(baseline.late);
  const auto count_started = [](const std::string& reply) -> std::uint64_t {
    const auto at = reply.find("(sandboxes-started . ");
    return at == std::string::npos ? 0 : std::strtoull(reply.c_str() + at + 21, nullptr, 10);
  };
  const std::uint64_t started_before = count_started(before), started_after = count_started(stats);
  row.started = started_after > started_before ? started_after - started_before : 0;
  row.baseline_rt = o.priority <= 0 ? "not asked" : baseline.grant.fifo ? "SCHED_FIFO " + std::to_string(o.priority)
                                                                        : "SCHED_FIFO refused (" + baseline.grant.refusal + ")";
  return row;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one.empty() ? "unknown" : one + " " + five + " " + fifteen;
}

std::string ms(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", s * 1e3);
  return text;
}

std::string triple(const Stats& s) {
  return s.valid && s.count ? ms(s.p50) + " / " + ms(s.p99) + " / " + ms(s.max) : std::string("none");
}

}  // namespace

int run_realtime_bench(const std::vector<std::string>& args) {
  Options o;
  try {
    o = parse(args);
  } catch (const std::invalid_argument& e) {
    return usage_error("bench", e.what());
  }
  utsname u{};
  ::uname(&u);
  std::printf("machine: %s, %u logical CPUs; kernel %s %s %s; load average %s (1, 5, 15 min) at the start\n",
              cpu_model().c_str(), std::thread::hardware_concurrency(), u.sysname, u.release, u.machine,
              load_average().c_str());
  const char* what = o.load_kind == "busy"    ? "each spinning its sandbox's CPU"
                     : o.load_kind == "start" ? "each connecting, asking (+ 1 2) and disconnecting, in a loop"
                                              : "looping (status), (tool-pose), (+ 1 2)";
  if (!o.daemon.empty()) std::printf("daemon: %s serve\n", o.daemon.c_str());
  std::printf("window %g s per run; loaded runs (%s): 1 client moving the arm + %d clients %s\n", o.seconds,
              o.load_kind.c_str(), o.load, what);
  std::fflush(stdout);
  std::vector<Row> rows;
  int status = 0;
  for (const std::string& timing : o.timings) {
    for (const int clients : o.load > 0 ? std::vector<int>{0, o.load} : std::vector<int>{0}) {
      for (const int view : o.view_clients.empty() ? std::vector<int>{-1} : o.view_clients) {
        try {
          rows.push_back(measure(o, timing, clients, view));
          const Row& r = rows.back();
          std::printf("run: timing %s (ALTER %g ms), load %d%s: daemon %s; baseline %s\n", r.timing.c_str(),
                      r.alter_period_ms, r.load, view >= 0 ? (", view clients " + std::to_string(view)).c_str() : "",
                      r.daemon_rt.c_str(), r.baseline_rt.c_str());
          if (r.errors) {
            std::printf("  %llu load client(s) saw an error reply, the first: %s\n",
                        static_cast<unsigned long long>(r.errors), r.first_error.c_str());
            status = 1;
          }
          if (!r.view_error.empty()) {
            std::printf("  a view client stopped reading: %s\n", r.view_error.c_str());
            status = 1;
          }
        } catch (const std::exception& e) {
          std::printf("run: timing %s, load %d failed: %s\n", timing.c_str(), clients, e.what());
          status = 1;
        }
        std::fflush(stdout);
      }
    }
  }
  std::printf("\n| timing | ALTER period | load | cycle lateness p50 / p99 / max (ms) | cycles | step lateness p50 / p99 / max (ms) "
              "| baseline p50 / p99 / max (ms) | baseline wake-ups | overruns | requests | moves | sandboxes started "
              "| fresh client (+ 1 2) (s) |%s\n", o.view_clients.empty() ? "" : " view clients | view frames/s each |");
  std::printf("| --- | ---: | --- | --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |%s\n",
              o.view_clients.empty() ? "" : " ---: | --- |");
  for (const Row& r : rows) {
    char fresh[32] = "error";
    if (r.fresh >= 0) std::snprintf(fresh, sizeof fresh, "%.2f", r.fresh);
    std::string view;
    if (r.view >= 0) {
      view = " " + std::to_string(r.view) + " |";
      for (std::size_t k = 0; k < r.view_fps.size(); ++k) {
        char rate[32];
        std::snprintf(rate, sizeof rate, "%s%.1f", k ? " " : " ", r.view_fps[k]);
        view += rate;
      }
      view += r.view_fps.empty() ? " - |" : " |";
    }
    std::printf("| %s | %g ms | %d %s | %s | %llu | %s | %s | %llu | %llu | %llu | %llu | %llu | %s |%s\n", r.timing.c_str(),
                r.alter_period_ms, r.load, r.kind.c_str(), triple(r.cycles).c_str(),
                static_cast<unsigned long long>(r.cycles.count), triple(r.steps).c_str(), triple(r.baseline).c_str(),
                static_cast<unsigned long long>(r.baseline.count), static_cast<unsigned long long>(r.overruns),
                static_cast<unsigned long long>(r.requests), static_cast<unsigned long long>(r.moves),
                static_cast<unsigned long long>(r.started), fresh, view.c_str());
  }
  std::printf("real-time scheduling: %s\n", rows.empty() ? "unknown" : (rows.front().daemon_rt + " (daemon); " +
                                                                         rows.front().baseline_rt + " (baseline)").c_str());
  std::printf("load average %s at the end\n", load_average().c_str());
  std::printf(
      "Lateness: how long after its absolute deadline a controller cycle (cycle) or any physics step (step) of the\n"
      "daemon's control thread started (10 us histogram bins, upper edges); the baseline is a bare clock_nanosleep loop\n"
      "at 1 ms in this process, at the same priority, over the same window. overruns: times the daemon fell 100 ms\n"
      "behind and restarted its schedule. fresh client: from connecting to the reply of a new client's first\n"
      "(+ 1 2), which starts its sandbox, a quarter into the window.\n");
  if (!o.view_clients.empty()) {
    std::printf(
        "View: the daemon ran with --view 0 (frames at up to 60 Hz); view frames/s: what each scripted WebSocket\n"
        "client received over the window (it reads as fast as it can and draws nothing).\n");
  }
  return status;
}

}  // namespace armmon::daemon
