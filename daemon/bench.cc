#include "daemon/bench.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "daemon/arm_monitor.h"
#include "daemon/control_loop.h"
#include "daemon/shape_syntax.h"

namespace armmon::daemon {
namespace {

struct Scene {
  const char* name;
  const char* peg;
  bool push;  // MCOMPLY at 10 mm/s into the hole, else hold still
};

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

double run_scene(const Scene& scene, double seconds, double* simulated) {
  RobotSettings settings;
  settings.cell.peg_shape = parse_shape(scene.peg);
  World world(settings);
  if (scene.push) {
    MComplyParameters p;
    p.accommodation = accommodation_from_gains((Vector6() << 1e-3, 1e-3, 1e-3, 0.01 * M_PI / 180 * 1e3,
                                                0.01 * M_PI / 180 * 1e3, 0.01 * M_PI / 180 * 1e3).finished());
    p.bias << 0, 0, 0.010, 0, 0, 0;
    p.timeout = seconds;
    world.controller.start(std::make_unique<MComplyMotion>(p, Pose::Identity()));
  }
  const double t0 = world.cell.time();
  const auto wall0 = std::chrono::steady_clock::now();
  while (world.cell.time() - t0 < seconds) {
    world.controller.before_physics_step(false);
    world.cell.step();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  *simulated = world.cell.time() - t0;
  return *simulated / wall;
}

}  // namespace

int run_bench(const std::vector<std::string>& args) {
  double seconds = 5;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--seconds" && i + 1 < args.size()) {
      seconds = std::stod(args[++i]);
    } else {
      std::fprintf(stderr, "armmon bench: unknown argument %s\n", args[i].c_str());
      return 2;
    }
  }
  std::printf("machine: %s, %u hardware threads; one core used; physics step 1 ms, paper timing\n",
              cpu_model().c_str(), std::thread::hardware_concurrency());
  std::printf("%-28s %10s %10s %12s\n", "scene", "sim_s", "wall_s", "real_time_x");
  const Scene scenes[] = {{"arm holding still", "round", false},
                          {"round peg pushed into hole", "round", true},
                          {"triangle peg pushed into hole", "triangle", true}};
  for (const Scene& scene : scenes) {
    double simulated = 0;
    const double factor = run_scene(scene, seconds, &simulated);
    std::printf("%-28s %10.2f %10.3f %12.2f\n", scene.name, simulated, simulated / factor, factor);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace armmon::daemon
