// SPDX-License-Identifier: Apache-2.0
#include "daemon/guile/shell.h"

#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <iostream>

#include "daemon/guile/bounded_writer.h"
#include "daemon/guile/primitive_registry.h"
#include "daemon/guile/scheme_robot.h"
#include "daemon/guile/scheme_support.h"

namespace armmon::daemon {
namespace {

ARMMON_DEFINE(scm_armmon_sys_bounded_write, "%bounded-write", kLocal, 1, 0, 0, (SCM value), "X",
              "X as `write` prints it, but elided past a depth and length limit.") {
  return scm_from_utf8_string(bounded_write(value).text.c_str());
}

struct Job {
  const ShellOptions* options;
  enum class Kind { repl, script, eval } kind;
  std::string text;
  std::vector<std::string> args;
  int status = 1;
  int exit_request = -1;  // set by (exit N)
};

// (exit N) in user code arrives as a `quit` throw: it is a request, not an error.
SCM error_handler(void* data, SCM key, SCM args) {
  if (scm_is_eq(key, scm_from_utf8_symbol("quit"))) {
    auto* job = static_cast<Job*>(data);
    SCM code = scm_is_pair(args) ? scm_car(args) : SCM_BOOL_T;
    job->exit_request = scm_is_integer(code) ? scm_to_int(code) : (scm_is_false(code) ? 1 : 0);
    return SCM_BOOL_F;
  }
  SCM to_line = scm_c_public_ref("armmon shell", "error->line");
  SCM line = scm_call_2(to_line, key, args);
  char* text = scm_to_utf8_string(line);
  std::fprintf(stderr, "armmon: %s\n", text);
  free(text);
  return SCM_BOOL_F;
}

SCM eval_body(void* data) {
  auto* job = static_cast<Job*>(data);
  SCM value = scm_c_eval_string(job->text.c_str());
  // Through Guile's port, so the value comes after whatever the expression displayed; nothing for no value, as
  // the REPL.
  SCM port = scm_current_output_port();
  if (scm_is_eq(value, SCM_UNSPECIFIED)) {
    scm_force_output(port);
    return SCM_BOOL_T;
  }
  scm_puts(bounded_write(value).text.c_str(), port);
  scm_newline(port);
  scm_force_output(port);
  return SCM_BOOL_T;
}

SCM script_body(void* data) {
  auto* job = static_cast<Job*>(data);
  // Form by form, so an error says its file, line and column (scheme/armmon/shell.scm, run-script).
  scm_call_1(scm_c_public_ref("armmon shell", "run-script"), scm_from_utf8_string(job->text.c_str()));
  scm_force_output(scm_current_output_port());
  return SCM_BOOL_T;
}

SCM repl_body(void*) {
  scm_call_0(scm_c_public_ref("armmon shell", "armmon-repl"));
  return SCM_BOOL_T;
}

SCM start_trace(void* data) {
  auto* job = static_cast<Job*>(data);
  scm_call_1(scm_c_public_ref("armmon primitives", "%trace-start"),
             scm_from_utf8_string(job->options->trace_file.c_str()));
  return SCM_BOOL_T;
}

SCM stop_trace(void*) {
  scm_call_0(scm_c_public_ref("armmon primitives", "%trace-stop"));
  return SCM_BOOL_T;
}

void* run_job(void* data) {
  auto* job = static_cast<Job*>(data);
  initialise_scheme();
  std::unique_ptr<ControlLoop> loop;
  try {
    loop = std::make_unique<ControlLoop>(job->options->robot);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armmon: error in the cell's settings: %s\n", e.what());
    job->status = 1;
    return nullptr;
  }
  bind_robot(loop.get());
  std::shared_ptr<void> attached;
  if (job->options->attach) {
    try {
      attached = job->options->attach(*loop);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "armmon: %s\n", e.what());
      bind_robot(nullptr);
      job->status = 1;
      return nullptr;
    }
  }
  // A live status line while a motion runs in real time at a terminal (the REPL only; --quiet turns it off).
  set_motion_progress(job->kind == Job::Kind::repl && !job->options->quiet &&
                      job->options->robot.pace == Pace::realtime && isatty(2));
  bool ok = true;
  if (!job->options->trace_file.empty()) {
    ok = scm_is_true(scm_c_catch(SCM_BOOL_T, start_trace, job, error_handler, job, nullptr, nullptr));
  }
  if (ok) {
    std::vector<SCM> argv{scm_from_utf8_string("armmon")};
    if (job->kind == Job::Kind::script) argv.push_back(scm_from_utf8_string(job->text.c_str()));
    for (const auto& a : job->args) argv.push_back(scm_from_utf8_string(a.c_str()));
    SCM list = SCM_EOL;
    for (auto it = argv.rbegin(); it != argv.rend(); ++it) list = scm_cons(*it, list);
    scm_set_program_arguments_scm(list);
    scm_call_0(scm_c_public_ref("armmon shell", "install-interrupt-handler"));
    scm_t_catch_body body = job->kind == Job::Kind::eval ? eval_body : job->kind == Job::Kind::script ? script_body : repl_body;
    ok = scm_is_true(scm_c_catch(SCM_BOOL_T, body, job, error_handler, job, nullptr, nullptr));
  }
  if (!job->options->trace_file.empty()) {
    scm_c_catch(SCM_BOOL_T, stop_trace, job, error_handler, job, nullptr, nullptr);
  }
  set_motion_progress(false);
  bind_robot(nullptr);
  attached.reset();
  loop.reset();
  job->status = job->exit_request >= 0 ? job->exit_request : (ok ? 0 : 1);
  return nullptr;
}

int run(Job job) {
  setenv("GUILE_AUTO_COMPILE", "0", 1);
  scm_with_guile(run_job, &job);
  return job.status;
}

}  // namespace

std::string scheme_directory() {
  const char* overridden = std::getenv("ARMMON_SCHEME_DIR");
  return overridden && *overridden ? overridden : ARMMON_SCHEME_DIR;
}

std::string scheme_compiled_directory() {
  if (const char* chosen = std::getenv("ARMMON_SCHEME_COMPILED_DIR")) return chosen;
  // Bytecode compiled from another tree's sources would shadow the chosen ones.
  const char* overridden = std::getenv("ARMMON_SCHEME_DIR");
  return overridden && *overridden ? "" : ARMMON_SCHEME_COMPILED_DIR;
}

void add_scheme_load_path() {
  const auto prepend = [](const char* variable, const std::string& dir) {
    SCM path = scm_c_lookup(variable);
    scm_variable_set_x(path, scm_cons(scm_from_utf8_string(dir.c_str()), scm_variable_ref(path)));
  };
  prepend("%load-path", scheme_directory());
  // Guile takes a module's .go from here when it is newer than its .scm, and otherwise interprets the source.
  if (const std::string compiled = scheme_compiled_directory(); !compiled.empty()) {
    prepend("%load-compiled-path", compiled);
  }
}

void initialise_scheme() {
  static bool done = false;
  if (done) return;
  done = true;
  define_primitives_module();
  add_scheme_load_path();
  scm_c_use_module("armmon core");
  // The local shell is the simulator's console and the scorer's (scripts, the REPL, eval): the ground truth is
  // there. A strategy's module imports only (armmon core) and so never sees it.
  scm_c_use_module("armmon truth");
  scm_c_use_module("armmon shell");
  scm_c_use_module("armmon help");
  // Docstrings and messages carry units such as N·mm: speak UTF-8 whatever the locale (CI's is often C).
  scm_c_eval_string("(begin (fluid-set! %default-port-encoding \"UTF-8\")"
                    " (set-port-encoding! (current-output-port) \"UTF-8\")"
                    " (set-port-encoding! (current-error-port) \"UTF-8\"))");
}

int run_repl(const ShellOptions& options) { return run(Job{&options, Job::Kind::repl, "", {}}); }

int run_script(const ShellOptions& options, const std::string& file, const std::vector<std::string>& args) {
  return run(Job{&options, Job::Kind::script, file, args});
}

int run_eval(const ShellOptions& options, const std::string& expression) {
  return run(Job{&options, Job::Kind::eval, expression, {}});
}

}  // namespace armmon::daemon
