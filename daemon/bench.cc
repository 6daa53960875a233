#include "daemon/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include <LinearMath/btScalar.h>

#include "daemon/arm_monitor.h"
#include "daemon/control_loop.h"
#include "daemon/shape_syntax.h"
#include "sim/collision_geometry.h"

// Three scenes, each driven on this thread without the control loop (one core, no threads, fast pace):
//   hold      the arm holds its start pose, the peg 30 mm above the block: arm, servo, spring and solver, no contact.
//   round     the round peg pushed into its hole (64-gon, chamfered) by the paper's MCOMPLY command.
//   triangle  the same with the triangular peg.
// A push is set up untimed: a straight move to 0.5 mm above the opening, offset 1 mm sideways so the peg lands on
// the chamfer, a settle, a tare, then MCOMPLY (gains 1 (mm/s)/N and .01 (deg/s)/(N mm), 10 mm/s down, no force
// stop). The clock starts at the first step with a contact point (the cell's ground truth), so the timed window
// is chamfer, wall and bottom contact; the fraction of timed steps with a contact point is printed to show it.

namespace armmon::daemon {
namespace {

struct Scene {
  const char* name;
  const char* peg;
  bool push;  // MCOMPLY into the hole, else hold still in the air
};

constexpr Scene kScenes[] = {{"hold", "round", false}, {"holdtri", "triangle", false}, {"round", "round", true}, {"triangle", "triangle", true}};

// The push's set-up, in the hole frame H (z into the hole), m.
constexpr double kApproachGap = 0.5e-3;     // tip above the top face
constexpr double kApproachOffset = 1.0e-3;  // sideways, along H's x and -y: onto the chamfer (2 mm wide)
// The triangle (30 x 55 mm) makes edge boxes that stick out of the default 60 mm half-width block; a wider block
// changes only the outer frame pieces, which the peg never comes near.
constexpr double kTriangleBlockHalfWidth = 0.08;

struct Result {
  double simulated = 0;  // s
  double wall = 0;       // s
  std::int64_t steps = 0;
  std::int64_t steps_in_contact = 0;
  std::int64_t contact_points = 0;  // summed over the steps
  double deepest_penetration = 0;   // m
  double depth_end = 0;             // m of the peg's tip below the top face at the end
  int hole_pieces = 0;              // children of the block's compound shape
  std::string note;                 // set when the push did not behave (no contact, motion ended)
};

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

RobotSettings scene_settings(const Scene& scene, double physics_step) {
  RobotSettings settings;
  settings.cell.peg_shape = parse_shape(scene.peg);
  if (std::string(scene.peg) == "triangle") settings.cell.block_half_width = kTriangleBlockHalfWidth;
  settings.timing.physics_step = physics_step;
  return settings;
}

// The same compound the cell builds for its block, to count its pieces.
int hole_pieces(const sim::CellSettings& cell) {
  const sim::HoleGeometry hole{sim::Section::make(cell.peg_shape), cell.clearance,       cell.hole_depth,
                               cell.hole_chamfer,                 cell.block_half_width, cell.block_height};
  sim::ShapeStore store;
  return sim::build_block_shape(hole, cell.contact_margin, store)->getNumChildShapes();
}

void step(World& world, Result* r, bool timed) {
  world.controller.before_physics_step(false);
  world.cell.step();
  if (!timed) return;
  const sim::ContactSummary& contact = world.cell.contact();
  ++r->steps;
  r->contact_points += contact.count;
  if (contact.count > 0) ++r->steps_in_contact;
  r->deepest_penetration = std::max(r->deepest_penetration, contact.deepest_penetration);
}

void run_untimed(World& world, double seconds, Result* r) {
  const std::int64_t end = world.cell.steps() + static_cast<std::int64_t>(seconds / world.cell.physics_step() + 0.5);
  while (world.cell.steps() < end) step(world, r, false);
}

Result run_scene(const Scene& scene, double seconds, double physics_step) {
  const RobotSettings settings = scene_settings(scene, physics_step);
  Result r;
  r.hole_pieces = hole_pieces(with_timing(settings.cell, settings.timing));
  World world(settings);
  if (scene.push) {
    const Pose X_WT_above =
        world.cell.X_WH() * Eigen::Translation3d(kApproachOffset, -kApproachOffset, -kApproachGap);
    world.controller.start(std::make_unique<StraightMove>(X_WT_above, Vector6::Zero(), Pose::Identity()));
    for (int i = 0; world.controller.busy() && i < 10 * 1000 * 1000; ++i) step(world, &r, false);
    if (world.controller.last_completion().outcome != Outcome::reached)
      throw std::runtime_error("the approach to the opening did not arrive: " + world.controller.last_completion().detail);
    run_untimed(world, 0.3, &r);  // let the payload settle on its spring before the tare
    world.cell.sensor().tare();
    MComplyParameters p;
    p.accommodation = accommodation_from_gains(
        (Vector6() << 1e-3, 1e-3, 1e-3, 0.01 * M_PI / 180 * 1e3, 0.01 * M_PI / 180 * 1e3, 0.01 * M_PI / 180 * 1e3)
            .finished());
    p.bias << 0, 0, 0.010, 0, 0, 0;
    p.timeout = 0;  // none: the push goes on against the bottom
    world.controller.start(std::make_unique<MComplyMotion>(p, Pose::Identity()));
    const std::int64_t give_up = world.cell.steps() + static_cast<std::int64_t>(2.0 / physics_step);
    while (world.cell.contact().count == 0 && world.cell.steps() < give_up) step(world, &r, false);
    if (world.cell.contact().count == 0) r.note = "no contact within 2 s of the push's start";
  }
  const std::int64_t timed_steps = static_cast<std::int64_t>(seconds / physics_step + 0.5);
  const std::int64_t start = world.cell.steps();
  const auto wall0 = std::chrono::steady_clock::now();
  while (world.cell.steps() - start < timed_steps) step(world, &r, true);
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.simulated = static_cast<double>(r.steps) * physics_step;
  r.depth_end = world.cell.peg_in_hole().depth;
  if (scene.push && !world.controller.busy() && r.note.empty())
    r.note = std::string("MCOMPLY ended early: ") + to_string(world.controller.last_completion().outcome);
  return r;
}

[[noreturn]] void usage_error(const std::string& message) { throw std::invalid_argument(message); }

double number_after(const std::vector<std::string>& args, std::size_t* i) {
  if (*i + 1 >= args.size()) usage_error(args[*i] + " needs a value");
  const std::string& text = args[++*i];
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(value > 0)) usage_error(args[*i - 1] + ": expected a positive number, got '" + text + "'");
  return value;
}

}  // namespace

int run_bench(const std::vector<std::string>& args) {
  double seconds = 5;
  double step_ms = 1;
  std::string only = "all";
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      if (args[i] == "--seconds") {
        seconds = number_after(args, &i);
      } else if (args[i] == "--step") {
        step_ms = number_after(args, &i);
        if (step_ms > 2) usage_error("--step: at most 2 ms");
      } else if (args[i] == "--scene" && i + 1 < args.size()) {
        only = args[++i];
        if (only != "all" && only != "hold" && only != "holdtri" && only != "round" && only != "triangle")
          usage_error("--scene: expected hold, round, triangle or all, got '" + only + "'");
      } else {
        usage_error("unknown argument " + args[i]);
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr,
                 "armmon bench: %s\nusage: armmon bench [--seconds S] [--step MS] [--scene hold|round|triangle|all]\n",
                 e.what());
    return 2;
  }
  const double physics_step = step_ms * 1e-3;
  std::printf("machine: %s, %u logical CPUs; one core used (no threads)\n", cpu_model().c_str(),
              std::thread::hardware_concurrency());
  std::printf("Bullet %d.%02d, %s precision; physics step %g ms; paper timing; %g s simulated per scene\n",
              btGetVersion() / 100, btGetVersion() % 100, btIsDoublePrecision() ? "double" : "single", step_ms, seconds);
  std::printf("%-9s %6s %7s %8s %8s %12s %8s %8s %11s %9s\n", "scene", "pieces", "sim_s", "wall_s", "us/step",
              "real_time_x", "contact", "points", "deepest_um", "depth_mm");
  int status = 0;
  for (const Scene& scene : kScenes) {
    if (only != "all" && only != scene.name) continue;
    try {
      const Result r = run_scene(scene, seconds, physics_step);
      const double steps = static_cast<double>(std::max<std::int64_t>(r.steps, 1));
      std::printf("%-9s %6d %7.2f %8.3f %8.1f %12.2f %7.1f%% %8.2f %11.2f %9.2f\n", scene.name, r.hole_pieces,
                  r.simulated, r.wall, 1e6 * r.wall / steps, r.simulated / r.wall,
                  100.0 * static_cast<double>(r.steps_in_contact) / steps, static_cast<double>(r.contact_points) / steps,
                  1e6 * r.deepest_penetration, 1e3 * r.depth_end);
      if (!r.note.empty()) {
        std::printf("  %s: %s\n", scene.name, r.note.c_str());
        status = 1;
      }
    } catch (const std::exception& e) {
      std::printf("%-9s failed: %s\n", scene.name, e.what());
      status = 1;
    }
    std::fflush(stdout);
  }
  std::printf("pieces: children of the block's compound; contact: timed steps with a peg-block contact point; points: "
              "their mean count per step;\ndeepest_um: deepest penetration; depth_mm: the tip below the top face at "
              "the end. Pushes are timed from their first contact.\n");
  return status;
}

}  // namespace armmon::daemon
