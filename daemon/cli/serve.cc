// SPDX-License-Identifier: Apache-2.0
// armmon serve: the daemon, and the sandbox process it starts (docs/protocol.md).
#include "daemon/cli/serve.h"

#include "daemon/cli/command_line.h"

#include <arpa/inet.h>
#include <libguile.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/cli/token_file.h"
#include "daemon/control/control_loop.h"
#include "daemon/guile/scheme_robot.h"
#include "daemon/server/sandbox_worker.h"
#include "daemon/server/server.h"
#include "daemon/server/server_telemetry.h"
#include "daemon/view/view_observer.h"
#include "daemon/view/view_scene.h"
#include "daemon/view/view_server.h"
#include "protocol/sexp_view.h"

namespace armmon::daemon {
namespace {

double parse_double(const std::string& option, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    throw ArgError{option + ": expected a number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" +
                   text + "'"};
  }
  return v;
}

long parse_long(const std::string& option, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || errno != 0 || v < lo || v > hi) {
    throw ArgError{option + ": expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                   ", got '" + text + "'"};
  }
  return v;
}

bool is_loopback(const std::string& address) {
  in_addr v4{};
  if (inet_pton(AF_INET, address.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, address.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;
}

std::string this_executable() {
  char path[4096];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
  if (n <= 0) return "armmon";
  path[n] = '\0';
  return path;
}

// --- the daemon ---

struct ServeJob {
  const ShellOptions* shell;
  ServerOptions server;
  std::string repl_server;  // PORT or PATH; empty: none
  int view_port = -1;       // the browser's view (docs/view.md); -1: none
  int status = 1;
};

SCM report_error(void*, SCM key, SCM args) {
  SCM line = scm_call_2(scm_c_public_ref("armmon shell", "error->line"), key, args);
  char* text = scm_to_utf8_string(line);
  std::fprintf(stderr, "armmon: %s\n", text);
  free(text);
  return SCM_BOOL_F;
}

SCM eval_string(void* code) {
  scm_c_eval_string(static_cast<const char*>(code));
  return SCM_BOOL_T;
}

bool eval_checked(const std::string& code) {
  return scm_is_true(scm_c_catch(SCM_BOOL_T, eval_string, const_cast<char*>(code.c_str()), report_error, nullptr,
                                 nullptr, nullptr));
}

void* run_server(void* server) {
  static_cast<Server*>(server)->run();
  return nullptr;
}

void* destroy_server(void* server) {
  delete static_cast<Server*>(server);
  return nullptr;
}

void* destroy_loop(void* loop) {
  delete static_cast<ControlLoop*>(loop);
  return nullptr;
}

void* serve_main(void* data) {
  auto* job = static_cast<ServeJob*>(data);
  initialise_scheme();
  ControlLoop* loop = nullptr;
  try {
    loop = new ControlLoop(job->shell->robot);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armmon: error in the cell's settings: %s\n", e.what());
    return nullptr;
  }
  TelemetryHub hub;
  // With the view, its observer takes the loop's one slot and passes every step on to the hub.
  view::ViewObserver view_observer(&hub);
  StepObserver* observer = job->view_port >= 0 ? static_cast<StepObserver*>(&view_observer) : &hub;
  loop->set_step_observer(observer);
  loop->post([observer](World& w) { observer->after_step(w, nullptr); }).get();  // a snapshot before the first step
  bind_robot(loop);
  bool ok = true;
  const std::string& trace = job->shell->trace_file;
  if (!trace.empty()) {
    ok = eval_checked("((@ (armmon primitives) %trace-start) " + protocol::quote_string(trace) + ")");
  }
  Server* server = nullptr;
  if (ok) {
    try {
      server = new Server(job->server, *loop, hub);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "armmon: %s\n", e.what());
      ok = false;
    }
  }
  view::ViewServer* view_server = nullptr;
  if (ok && job->view_port >= 0) {
    const bool truth = job->server.sandbox.scoring;
    std::string scene = loop->post([truth](World& w) {
      view::SceneGeometry g = view::geometry_of(w.cell, w.settings.timing.name, truth);
      g.title = "live";
      return view::scene_json(g);
    }).get();
    try {
      view::ViewOptions v;
      v.port = static_cast<unsigned short>(job->view_port);
      view_server = new view::ViewServer(v, *loop, view_observer, std::move(scene), truth);
      view_server->start();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "armmon: %s\n", e.what());
      ok = false;
    }
  }
  bool repl = false;
  if (ok && !job->repl_server.empty()) {
    const std::string& r = job->repl_server;
    const bool port = r.find_first_not_of("0123456789") == std::string::npos;
    const std::string socket = port ? "(make-tcp-server-socket #:host \"127.0.0.1\" #:port " + r + ")"
                                    : "(make-unix-domain-server-socket #:path " + protocol::quote_string(r) + ")";
    // The socket file is created owner-only: Guile's REPL server is full Scheme, as the daemon's user.
    const mode_t mask = port ? 0 : ::umask(0177);
    ok = repl = eval_checked("(begin (use-modules (system repl server)) (spawn-server " + socket + "))");
    if (!port) ::umask(mask);
  }
  if (ok) {
    std::printf("listening on %s\n", server->endpoint().c_str());
    if (job->server.tcp && !job->server.unix_path.empty()) std::printf("listening on unix:%s\n", job->server.unix_path.c_str());
    if (repl) std::printf("repl server on %s\n", job->repl_server.c_str());
    if (view_server) std::printf("view on http://%s/\n", view_server->endpoint().c_str());
    std::fflush(stdout);
    scm_without_guile(run_server, server);
    job->status = 0;
  }
  if (repl) {
    eval_checked("(stop-server-and-clients!)");
    if (job->repl_server.find_first_not_of("0123456789") != std::string::npos) ::unlink(job->repl_server.c_str());
  }
  if (server) scm_without_guile(destroy_server, server);
  delete view_server;  // before the loop: it posts tasks to it
  if (!trace.empty()) eval_checked("((@ (armmon primitives) %trace-stop))");
  loop->set_step_observer(nullptr);
  bind_robot(nullptr);
  scm_without_guile(destroy_loop, loop);
  if (job->status == 0) std::fputs("armmon: stopped\n", stderr);
  return nullptr;
}

}  // namespace

int run_serve(const std::vector<std::string>& args, const ShellOptions& options) {
  ServeJob job;
  job.shell = &options;
  ServerOptions& s = job.server;
  s.port = kDefaultPort;
  std::string token_file;
  std::string sandbox_user;  // empty: nobody, when the daemon runs as root
  int worker_fd = -1;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (i + 1 >= args.size()) throw ArgError{a + ": missing value (or an unknown option)"};
      const std::string& v = args[++i];
      if (a == "--bind") {
        s.bind_address = v;
      } else if (a == "--port") {
        s.tcp = v != "none";
        if (s.tcp) s.port = static_cast<unsigned short>(parse_long(a, v, 0, 65535));
      } else if (a == "--unix") {
        if (v.empty()) throw ArgError{"--unix: expected the PATH of a socket"};
        s.unix_path = v;
      } else if (a == "--unix-mode") {
        char* end = nullptr;
        const long mode = std::strtol(v.c_str(), &end, 8);
        if (v.empty() || *end != '\0' || mode < 0 || mode > 0777 || (mode & 0600) != 0600) {
          throw ArgError{"--unix-mode: expected octal permissions with the owner's rw, like 600 or 660, got '" + v + "'"};
        }
        s.unix_mode = static_cast<unsigned>(mode);
      } else if (a == "--max-per-peer") {
        s.max_per_peer = static_cast<int>(parse_long(a, v, 1, 1000));
      } else if (a == "--request-deadline") {
        s.request_deadline = parse_double(a, v, 0.1, 3600);
      } else if (a == "--sandbox-budget-mib") {
        s.sandbox_budget_bytes = static_cast<std::size_t>(parse_long(a, v, 64, 1L << 30)) << 20;
      } else if (a == "--token-file") {
        token_file = v;
      } else if (a == "--max-clients") {
        s.max_clients = static_cast<int>(parse_long(a, v, 1, 1000));
      } else if (a == "--repl-server") {
        job.repl_server = v;
      } else if (a == "--idle-timeout") {
        s.idle_timeout = parse_double(a, v, 0.1, 1e6);
      } else if (a == "--max-request-bytes") {
        s.max_request_bytes = static_cast<std::size_t>(parse_long(a, v, 256, 16 << 20));
      } else if (a == "--request-seconds") {
        s.sandbox.request_seconds = parse_double(a, v, 0.01, 3600);
      } else if (a == "--request-mib") {
        s.sandbox.request_bytes = static_cast<std::size_t>(parse_long(a, v, 1, 1 << 20)) << 20;
      } else if (a == "--client-mib") {
        s.sandbox.client_bytes = static_cast<std::size_t>(parse_long(a, v, 64, 1 << 20)) << 20;
      } else if (a == "--client-seconds") {
        s.sandbox.client_seconds = parse_double(a, v, 1, 1e7);
      } else if (a == "--sandbox-stderr") {
        s.sandbox_stderr = s.sandbox.may_write_stderr = v == "yes";
      } else if (a == "--scoring") {
        if (v != "yes" && v != "no") throw ArgError{"--scoring: expected yes or no, got '" + v + "'"};
        s.sandbox.scoring = v == "yes";
      } else if (a == "--view") {
        job.view_port = static_cast<int>(parse_long(a, v, 0, 65535));
      } else if (a == "--sandbox-user") {
        sandbox_user = v;
      } else if (a == "--sandbox-starts") {
        s.sandbox_starts = static_cast<int>(parse_long(a, v, 1, 64));
      } else if (a == "--sandbox-identity") {  // the daemon's to its worker: UID:GID:NPROC-HEADROOM
        SandboxIdentity& id = s.sandbox.identity;
        unsigned long uid = 0, gid = 0;
        long headroom = 0;
        if (std::sscanf(v.c_str(), "%lu:%lu:%ld", &uid, &gid, &headroom) != 3 || uid == 0 || gid == 0 ||
            headroom < 0) {
          throw ArgError{"--sandbox-identity: expected UID:GID:N, not root, got '" + v + "'"};
        }
        id.drop = true;
        id.uid = static_cast<uid_t>(uid);
        id.gid = static_cast<gid_t>(gid);
        id.nproc_headroom = headroom;
      } else if (a == "--worker") {
        worker_fd = static_cast<int>(parse_long(a, v, 3, 1023));
      } else {
        throw ArgError{"unknown option " + a +
                       did_you_mean(a, {"--bind", "--port", "--unix", "--unix-mode", "--token-file", "--max-clients",
                                        "--max-per-peer", "--request-deadline", "--sandbox-budget-mib", "--repl-server",
                                        "--idle-timeout", "--max-request-bytes", "--request-seconds", "--request-mib",
                                        "--client-mib", "--client-seconds", "--sandbox-stderr", "--scoring", "--view",
                                        "--sandbox-user", "--sandbox-starts", "--peg",
                                        "--clearance", "--depth", "--seed", "--timing", "--pace", "--trace"})};
      }
    }
    if (worker_fd >= 0) return run_sandbox_worker(worker_fd, s.sandbox);
    if (!token_file.empty()) s.token = read_token(token_file);
    if (!s.tcp && s.unix_path.empty()) throw ArgError{"--port none: give --unix PATH, or there is no way in"};
    if (s.tcp && !is_loopback(s.bind_address) && s.token.empty()) {
      throw ArgError{"--bind " + s.bind_address + ": binding beyond loopback needs --token-file (clients send (auth TOKEN) first)"};
    }
    if (!job.repl_server.empty() && job.repl_server.find_first_not_of("0123456789") == std::string::npos) {
      parse_long("--repl-server", job.repl_server, 1, 65535);
    } else if (job.repl_server.find(':') != std::string::npos && job.repl_server.find('/') == std::string::npos) {
      throw ArgError{"--repl-server " + job.repl_server + ": a PORT (on 127.0.0.1 only) or the PATH of a Unix socket, "
                     "not HOST:PORT (Guile's REPL server is full Scheme, never beyond loopback)"};
    }
  } catch (const ArgError& e) {
    return usage_error("serve", e.message);
  }
  if (!sandbox_user.empty() && geteuid() != 0) {
    return usage_error("serve", "--sandbox-user " + sandbox_user + ": the daemon is not root, so its sandboxes run "
                                "as its own user (only root can start them as another)");
  }
  try {
    s.sandbox.identity = resolve_sandbox_user(sandbox_user.empty() ? "nobody" : sandbox_user, s.max_clients);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "armmon serve: %s\n", e.what());
    return 2;
  }
  s.executable = this_executable();
  signal(SIGPIPE, SIG_IGN);
  setenv("GUILE_AUTO_COMPILE", "0", 1);
  scm_with_guile(serve_main, &job);
  return job.status;
}

}  // namespace armmon::daemon
