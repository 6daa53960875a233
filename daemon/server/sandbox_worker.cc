// SPDX-License-Identifier: Apache-2.0
#include "daemon/server/sandbox_worker.h"

#include <fcntl.h>
#include <libguile.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "daemon/guile/bounded_writer.h"
#include "daemon/guile/primitive_registry.h"
#include "daemon/guile/shell.h"
#include "daemon/server/sandbox_support.h"
#include "daemon/server/server_robot_calls.h"
#include "protocol/channel.h"

namespace armmon::daemon {
#ifdef ARMMON_TEST_ESCAPE
void install_test_escape(SCM module);  // the test build's hole in the allow-list (tests/wall/sandbox_escape.cc)
#endif
namespace {

using protocol::ChannelDecoder;
using protocol::ChannelFrame;
using protocol::ChannelType;

#ifdef ARMMON_TEST_ESCAPE
// The test build's control run turns the filter off, to show the test would see an escape.
bool wall_wanted() { return std::getenv("ARMMON_TEST_NO_WALL") == nullptr; }
#else
constexpr bool wall_wanted() { return true; }
#endif

struct Worker {
  int fd = -1;
  SandboxLimits limits;
  ChannelDecoder decoder{std::size_t{4} << 20};
  std::uint64_t request_id = 0;
  std::uint64_t call_seq = 0;
  pid_t daemon = 0;
};

Worker g_worker;

constexpr int kSandboxNice = 15;

[[noreturn]] void lost_daemon() { _exit(0); }

void send_frame(ChannelType type, std::uint64_t id, const std::string& payload) {
  const std::string bytes = protocol::encode_frame(type, id, payload);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(g_worker.fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) lost_daemon();
    done += static_cast<std::size_t>(n);
  }
}

// Blocks for the next frame from the daemon.
ChannelFrame receive_frame() {
  for (;;) {
    if (auto frame = g_worker.decoder.next()) return std::move(*frame);
    if (g_worker.decoder.bad()) lost_daemon();
    char buffer[65536];
    const ssize_t n = ::read(g_worker.fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) lost_daemon();
    g_worker.decoder.feed(std::string_view(buffer, static_cast<std::size_t>(n)));
  }
}

void* receive_without_guile(void* out) {
  *static_cast<ChannelFrame*>(out) = receive_frame();
  return nullptr;
}

SCM read_from_string(void* text) {
  return scm_call_1(scm_c_public_ref("guile", "read"), scm_open_input_string(*static_cast<SCM*>(text)));
}

SCM read_failed(void*, SCM, SCM) { return SCM_UNDEFINED; }

// (%robot-call NAME ARGS): sends the call to the daemon and waits for its answer.
SCM robot_call(SCM name, SCM args) {
  std::string text;
  {
    WriteLimits limits;
    limits.max_depth = 16;
    limits.max_list_length = 64;
    limits.max_chars = 64 * 1024;
    limits.max_integer_digits = 400;
    const WriteResult call = bounded_write(scm_cons(name, args), limits);
    if (call.truncated) {
      text.clear();
    } else {
      text = call.text;
    }
  }
  if (text.empty()) {
    scm_error(scm_from_utf8_symbol("wrong-type-arg"), "robot-call",
              "the arguments are too large or too deep for a robot call", SCM_EOL, SCM_BOOL_F);
  }
  const std::uint64_t seq = ++g_worker.call_seq;
  send_frame(ChannelType::call, seq, text);
  ChannelFrame answer;
  for (;;) {
    scm_without_guile(receive_without_guile, &answer);
    if (answer.type == ChannelType::answer && answer.id == seq) break;
    // Anything else now is out of turn (an answer to a call abandoned by an abort): dropped.
  }
  SCM answer_text = scm_from_utf8_string(answer.payload.c_str());
  SCM reply = scm_internal_catch(SCM_BOOL_T, read_from_string, &answer_text, read_failed, nullptr);
  if (scm_is_pair(reply) && scm_is_eq(scm_car(reply), scm_from_utf8_symbol("ok")) && scm_is_pair(scm_cdr(reply))) {
    return scm_cadr(reply);
  }
  if (scm_is_pair(reply) && scm_is_eq(scm_car(reply), scm_from_utf8_symbol("error")) &&
      scm_to_size_t(scm_length(reply)) == 3 && scm_is_symbol(scm_cadr(reply)) && scm_is_string(scm_caddr(reply))) {
    scm_error(scm_cadr(reply), nullptr, "~A", scm_list_1(scm_caddr(reply)), SCM_BOOL_F);
  }
  scm_error(scm_from_utf8_symbol("bad-reply"), nullptr, "the daemon's answer could not be read", SCM_EOL, SCM_BOOL_F);
  return SCM_UNSPECIFIED;
}

// The worker's (armmon primitives): the registry's procedures as usual, but each robot call a proxy.
void install_proxies() {
  SCM module = scm_c_resolve_module("armmon primitives");
  SCM proc = scm_c_make_gsubr("%robot-call", 2, 0, 0, reinterpret_cast<scm_t_subr>(robot_call));
  scm_c_module_define(module, "%robot-call", proc);
  for (const RobotCallInfo& call : robot_calls()) {
    if (call.is_truth && !g_worker.limits.scoring) continue;  // not even a proxy: the truth is not this session's
    const std::string code = std::string("(define (") + call.name + " . args) (%robot-call '" + call.name + " args))";
    scm_eval_string_in_module(scm_from_utf8_string(code.c_str()), module);
    SCM proxy = scm_variable_ref(scm_c_module_lookup(module, call.name));
    // The primitive's docstring, for (help NAME) in the session.
    if (const PrimitiveSpec* spec = find_primitive(call.name)) {
      scm_set_procedure_property_x(proxy, scm_from_utf8_symbol("documentation"),
                                   scm_from_utf8_string(spec->documentation().c_str()));
    }
  }
}

std::string reply_for(SCM result) {
  SCM kind = scm_car(result);
  if (scm_is_eq(kind, scm_from_utf8_symbol("ok"))) return ok_reply(scm_cdr(result));
  if (scm_is_eq(kind, scm_from_utf8_symbol("error"))) return error_reply(scm_cadr(result), scm_cddr(result));
  const SCM what = scm_cdr(result);
  const Worker& w = g_worker;
  if (scm_is_eq(what, scm_from_utf8_symbol("time-limit"))) {
    return error_reply("time-limit", "the request used more than " + std::to_string(w.limits.request_seconds) +
                                         " s of CPU time (waiting for a motion does not count)");
  }
  if (scm_is_eq(what, scm_from_utf8_symbol("memory-limit"))) {
    return error_reply("memory-limit", "the request allocated more than " +
                                           std::to_string(w.limits.request_bytes >> 20) + " MiB");
  }
  return error_reply("stack-limit", "the request nested deeper than the sandbox's stack allows");
}

struct Request {
  std::string text;
  std::string reply;
  SCM module;
};

SCM evaluate_body(void* data) {
  auto* r = static_cast<Request*>(data);
  SCM run = scm_c_public_ref("armmon sandbox", "run-request");
  SCM args = scm_list_5(scm_from_utf8_string(r->text.c_str()), r->module, scm_from_double(g_worker.limits.request_seconds),
                        scm_from_size_t(g_worker.limits.request_bytes), scm_from_size_t(g_worker.limits.stack_words));
  SCM result = scm_apply_0(run, args);
  r->reply = reply_for(result);
  return SCM_BOOL_T;
}

SCM evaluate_failed(void* data, SCM key, SCM args) {
  auto* r = static_cast<Request*>(data);
  r->reply = error_reply(key, args);
  return SCM_BOOL_F;
}

void* worker_main(void*) {
  define_primitives_module();
  install_proxies();
  add_scheme_load_path();
  SCM module = scm_call_1(scm_c_public_ref("armmon sandbox", "make-session-module"),
                          scm_from_bool(g_worker.limits.scoring));
  scm_gc_protect_object(module);
#ifdef ARMMON_TEST_ESCAPE
  install_test_escape(module);
#endif
  // The second wall, before any client code: Guile has started, its modules are loaded. The sandbox user, below
  // every normal thread, then the filter.
  if (const std::string why = become_sandbox_user(g_worker.limits.identity); !why.empty()) {
    std::fprintf(stderr, "armmon: sandbox: %s\n", why.c_str());
    _exit(1);
  }
  prctl(PR_SET_PDEATHSIG, SIGKILL);  // a change of user cleared it
  if (getppid() != g_worker.daemon) lost_daemon();
  if (const std::string why = lower_to_idle(); !why.empty()) {
    std::fprintf(stderr, "armmon: sandbox: %s\n", why.c_str());
    _exit(1);
  }
  if (const std::string why = wall_wanted() ? install_seccomp_wall() : ""; !why.empty()) {
    std::fprintf(stderr, "armmon: sandbox: %s; not serving without it\n", why.c_str());
    _exit(1);
  }
  send_frame(ChannelType::ready, 0, "");
  for (;;) {
    ChannelFrame frame;
    scm_without_guile(receive_without_guile, &frame);
    if (frame.type != ChannelType::eval) continue;
    g_worker.request_id = frame.id;
    Request request{std::move(frame.payload), {}, module};
    scm_c_catch(SCM_BOOL_T, evaluate_body, &request, evaluate_failed, &request, nullptr, nullptr);
    send_frame(ChannelType::result, frame.id, request.reply);
    scm_remember_upto_here_1(module);
  }
  return nullptr;
}

void limit(int resource, rlim_t soft, rlim_t hard) {
  const rlimit r{soft, hard};
  setrlimit(resource, &r);
}

}  // namespace

int run_sandbox_worker(int fd, const SandboxLimits& limits) {
  g_worker.fd = fd;
  g_worker.limits = limits;
  const pid_t daemon = getppid();
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (daemon == 1 || getppid() != daemon) return 0;  // the daemon is already gone
  // Nothing inherited but the channel and the standard descriptors (Asio's sockets are not close-on-exec).
  for (int other = 3; other < 1024; ++other) {
    if (other != fd) ::close(other);
  }
  if (chdir("/") != 0) return 1;
  setpriority(PRIO_PROCESS, 0, kSandboxNice);  // while Guile starts; SCHED_IDLE before the first request
  if (const std::string why = forbid_new_privileges(); !why.empty()) {
    std::fprintf(stderr, "armmon: sandbox: %s\n", why.c_str());
    return 1;
  }
  g_worker.daemon = daemon;
  if (!limits.may_write_stderr) limit(RLIMIT_FSIZE, 0, 0);
  limit(RLIMIT_CORE, 0, 0);
  limit(RLIMIT_NOFILE, 64, 64);
  limit(RLIMIT_AS, limits.client_bytes, limits.client_bytes);
  const auto cpu = static_cast<rlim_t>(std::ceil(limits.client_seconds));
  limit(RLIMIT_CPU, cpu, cpu + 5);
  signal(SIGPIPE, SIG_IGN);
  setenv("GUILE_AUTO_COMPILE", "0", 1);
  // One collector thread: an evaluation is one thread, and a marker per CPU in each of 64 sandboxes would be
  // thousands of threads on a large machine (and against RLIMIT_NPROC).
  setenv("GC_MARKERS", "1", 1);
  scm_with_guile(worker_main, nullptr);
  return 0;
}

}  // namespace armmon::daemon
