// SPDX-License-Identifier: Apache-2.0
// armmon view: serve a trace's replay page, or render one still of it through headless Chromium.
#include "daemon/cli/view_command.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "daemon/cli/command_line.h"
#include "daemon/control/control_loop.h"
#include "daemon/view/view_observer.h"
#include "daemon/view/view_scene.h"
#include "daemon/view/view_server.h"
#include "daemon/view/view_trace.h"

extern char** environ;

namespace armmon::daemon {

const char* kViewUsage =
    "usage: armmon view TRACE.csv [--port N] [--snapshot T --out FILE.png [--size WxH] [--camera NAME]]\n"
    "  Serves the cell's 3-D view of a recorded trace (armmon --trace) in the browser, with a time slider, play,\n"
    "  pause and speed (docs/view.md). Loopback only; reach it from elsewhere through an SSH tunnel.\n"
    "  --port N        the page's TCP port; 0 picks a free one                     [7302]\n"
    "  --snapshot T    instead, render the frame at T s (clamped to the trace) through headless Chromium\n"
    "  --out FILE.png  the still to write (with --snapshot)\n"
    "  --size WxH      the still's size in pixels                                  [1280x800]\n"
    "  --camera NAME   the still's camera: cell (the whole arm) or work (close on the block)  [cell]";

namespace {

struct Usage {
  std::string message;
};

std::string find_chromium() {
  if (const char* given = std::getenv("ARMMON_CHROMIUM"); given && *given) return given;
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (const char* name : {"chromium", "chromium-headless-shell", "chromium-browser", "google-chrome"}) {
    std::size_t start = 0;
    while (start <= dirs.size()) {
      const std::size_t end = dirs.find(':', start);
      const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
      const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  return "";
}

// Chromium renders the page at still time T; --virtual-time-budget lets it load and draw before the capture.
int snapshot(view::ViewServer& server, double t, const std::string& out, int width, int height,
             const std::string& camera) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) {
    std::fputs("armmon view: --snapshot needs Chromium (Debian: apt-get install chromium; or ARMMON_CHROMIUM=PATH)\n",
               stderr);
    return 1;
  }
  char profile[] = "/tmp/armmon-view-XXXXXX";
  if (!::mkdtemp(profile)) {
    std::fprintf(stderr, "armmon view: cannot make a temporary directory: %s\n", std::strerror(errno));
    return 1;
  }
  const std::string absolute = std::filesystem::absolute(out).string();
  std::error_code ignored;
  std::filesystem::remove(absolute, ignored);
  char still[64];
  std::snprintf(still, sizeof still, "%.6f", t);
  const std::string url = "http://" + server.endpoint() + "/?still=" + still + "&size=" + std::to_string(width) + "x" +
                          std::to_string(height) + "&camera=" + camera;
  std::vector<std::string> args = {chromium,
                                   "--headless",
                                   "--use-gl=swiftshader",
                                   "--enable-unsafe-swiftshader",
                                   "--disable-gpu-sandbox",
                                   "--hide-scrollbars",
                                   "--mute-audio",
                                   "--no-first-run",
                                   "--disable-extensions",
                                   "--user-data-dir=" + std::string(profile),
                                   "--window-size=" + std::to_string(width) + "," + std::to_string(height),
                                   "--virtual-time-budget=20000",
                                   "--screenshot=" + absolute,
                                   url};
  if (::geteuid() == 0) args.insert(args.begin() + 1, "--no-sandbox");  // Chromium refuses root otherwise
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, chromium.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (spawned == 0) ::waitpid(pid, &status, 0);
  std::filesystem::remove_all(profile, ignored);
  if (spawned != 0) {
    std::fprintf(stderr, "armmon view: cannot run %s: %s\n", chromium.c_str(), std::strerror(spawned));
    return 1;
  }
  struct stat st {};
  if (::stat(absolute.c_str(), &st) != 0 || st.st_size == 0) {
    std::fprintf(stderr, "armmon view: %s wrote no picture to %s (exit status %d)\n", chromium.c_str(),
                 absolute.c_str(), WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

double parse_seconds(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < 0) {
    throw Usage{"--snapshot: expected a time in s (not negative), got '" + text + "'"};
  }
  return v;
}

}  // namespace

namespace {

// The view of a local shell's loop: its observer on the loop's one slot, its server on its own thread.
struct LiveView {
  ControlLoop* loop = nullptr;
  view::ViewObserver observer;
  std::unique_ptr<view::ViewServer> server;
  ~LiveView() {
    server.reset();
    loop->set_step_observer(nullptr);
    loop->post([](World&) {}).get();  // the step that may still be reading the observer has ended
  }
};

}  // namespace

std::function<std::shared_ptr<void>(ControlLoop&)> live_view(int port) {
  return [port](ControlLoop& loop) -> std::shared_ptr<void> {
    auto live = std::make_shared<LiveView>();
    live->loop = &loop;
    loop.set_step_observer(&live->observer);
    loop.post([&live](World& w) { live->observer.after_step(w, nullptr); }).get();
    std::string scene = loop.post([](World& w) {
      view::SceneGeometry g = view::geometry_of(w.cell, w.settings.timing.name, true);
      g.title = "live";
      return view::scene_json(g);
    }).get();
    view::ViewOptions options;
    options.port = static_cast<unsigned short>(port);
    live->server = std::make_unique<view::ViewServer>(options, loop, live->observer, std::move(scene), true);
    live->server->start();
    std::fprintf(stderr, "armmon: view on http://%s/\n", live->server->endpoint().c_str());
    return live;
  };
}

int run_view(const std::vector<std::string>& args) {
  std::string trace, out;
  double still = -1;
  int width = 1280, height = 800;
  std::string camera = "cell";
  view::ViewOptions options;
  options.port = 7302;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw Usage{a + ": missing value"};
        return args[++i];
      };
      if (a == "--port") {
        const std::string& v = value();
        char* end = nullptr;
        const long port = std::strtol(v.c_str(), &end, 10);
        if (end == v.c_str() || *end != '\0' || port < 0 || port > 65535) {
          throw Usage{"--port: expected an integer from 0 to 65535, got '" + v + "'"};
        }
        options.port = static_cast<unsigned short>(port);
      } else if (a == "--snapshot") {
        still = parse_seconds(value());
      } else if (a == "--out") {
        out = value();
      } else if (a == "--size") {
        const std::string& v = value();
        if (std::sscanf(v.c_str(), "%dx%d", &width, &height) != 2 || width < 64 || height < 64 || width > 4096 ||
            height > 4096) {
          throw Usage{"--size: expected WxH, 64 to 4096 each, got '" + v + "'"};
        }
      } else if (a == "--camera") {
        camera = value();
        if (camera != "cell" && camera != "work") throw Usage{"--camera: expected cell or work, got '" + camera + "'"};
      } else if (a.size() > 1 && a[0] == '-') {
        throw Usage{"unknown option " + a + did_you_mean(a, {"--port", "--snapshot", "--out", "--size", "--camera"})};
      } else if (trace.empty()) {
        trace = a;
      } else {
        throw Usage{"one trace at a time (got " + trace + " and " + a + ")"};
      }
    }
    if (trace.empty()) throw Usage{"which TRACE.csv?"};
    if ((still >= 0) != !out.empty()) throw Usage{"--snapshot T and --out FILE.png go together"};
  } catch (const Usage& e) {
    return usage_error("view", e.message);
  }
  std::string json;
  try {
    json = view::replay_json(trace);
  } catch (const view::TraceError& e) {
    std::fprintf(stderr, "armmon view: %s\n", e.what());
    return 1;
  }
  if (still >= 0) options.port = 0;
  try {
    // The signals wait in sigwait below; blocked first so the io thread never takes them.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    if (still < 0) pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    view::ViewServer server(options, std::move(json));
    server.start();
    if (still >= 0) return snapshot(server, still, out, width, height, camera);
    std::printf("view on http://%s/\n", server.endpoint().c_str());
    std::fflush(stdout);
    int signal_number = 0;
    sigwait(&stop_signals, &signal_number);
    return 0;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "armmon view: %s\n", e.what());
    return 1;
  }
}

}  // namespace armmon::daemon
