// SPDX-License-Identifier: Apache-2.0
// Traces (daemon/control/trace.h): the columns and their units, one row per controller cycle for every motion,
// each row carrying that cycle's sample (dwells and joint moves included).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/control_loop.h"
#include "daemon/control/trace.h"
#include "sim/spatial.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) out.push_back(field);
  return out;
}

// What the controller reported at a cycle, SI, to compare with the row written for it.
struct Expected {
  double time, sample_age;
  std::int64_t cycle;
  Vector6 sample_C, moved_C, tool_W, tau;  // tau: the motors' joint torques, N·m
  int in_motion;
  char motion;  // 'j' joint move, 'd' dwell, 'm' mcomply
};

void run(World& world, TraceWriter& trace, std::unique_ptr<Motion> motion, char kind, std::vector<Expected>& out) {
  world.controller.start(std::move(motion));
  while (world.controller.busy()) {
    const bool cycled = world.controller.before_physics_step(false);
    world.cell.step();
    if (!cycled) continue;
    trace.record(world.cell, world.controller);
    const CycleReport& r = world.controller.report();
    out.push_back(Expected{r.time, r.sample_age, r.cycle, r.sample_C, r.moved_C,
                           sim::offset_from_pose(world.cell.X_WT_arm()),
                           world.cell.arm().motor_torques(world.cell.physics_step()), r.in_motion ? 1 : 0, kind});
  }
  trace.end_command(world.controller.last_completion());
}

}  // namespace

TEST_CASE("trace: the columns name their units", "[quick][trace]") {
  const std::vector<std::string> columns = split(trace_columns());
  REQUIRE(columns.size() == 44);
  CHECK(columns[0] == "time_s");
  CHECK(columns[1] == "cycle");
  for (int i = 2; i < 5; ++i) CHECK(columns[i].substr(columns[i].size() - 2) == "_N");
  for (int i = 5; i < 8; ++i) CHECK(columns[i].substr(columns[i].size() - 4) == "_Nmm");
  CHECK(columns[8] == "sample_age_ms");
  for (int i = 9; i < 12; ++i) CHECK(columns[i].substr(columns[i].size() - 3) == "_mm");
  for (int i = 12; i < 15; ++i) CHECK(columns[i].substr(columns[i].size() - 4) == "_deg");
  for (int i = 15; i < 18; ++i) CHECK(columns[i].substr(columns[i].size() - 3) == "_mm");
  for (int i = 18; i < 21; ++i) CHECK(columns[i].substr(columns[i].size() - 4) == "_deg");
  CHECK(columns[21] == "depth_mm");
  CHECK(columns[36] == "in_motion");
  CHECK(columns[37] == "on_bottom");
  for (int i = 38; i < 44; ++i) CHECK(columns[i] == "tau" + std::to_string(i - 37) + "_Nmm");
}

TEST_CASE("trace: one row per cycle, in the paper's units, each with its own cycle's sample",
          "[quick][trace][controller]") {
  RobotSettings settings;
  settings.cell.start_height = 0.060;  // well clear of the block
  World world(settings);
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/armmon-test-trace-" +
                           std::to_string(getpid()) + ".csv";
  std::vector<Expected> expected;
  {
    TraceWriter trace(path, settings, world.cell, world.controller);
    JointVector q = world.controller.q_command();
    q[0] += 2 * M_PI / 180;
    run(world, trace, std::make_unique<JointMove>(q), 'j', expected);
    run(world, trace, std::make_unique<Dwell>(0.3), 'd', expected);
    MComplyParameters p;
    p.bias = (Vector6() << 0, 0, 0.005, 0, 0, 0).finished();
    p.timeout = 0.3;
    run(world, trace, std::make_unique<MComplyMotion>(p, Pose::Identity()), 'm', expected);
  }
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  int headers = 0, ends = 0;
  bool seed = false;
  while (std::getline(in, line)) {
    if (line.rfind("# seed = ", 0) == 0) seed = true;
    if (line.rfind("# end ", 0) == 0) ++ends;
    if (line.empty() || line[0] == '#') continue;
    if (line == trace_columns()) {
      ++headers;
      continue;
    }
    rows.push_back(split(line));
  }
  std::remove(path.c_str());
  CHECK(seed);
  CHECK(headers == 1);
  CHECK(ends == 3);
  REQUIRE(rows.size() == expected.size());
  std::set<std::string> dwell_ages, joint_ages;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    const Expected& e = expected[i];
    INFO("row " << i << " (" << e.motion << "), cycle " << e.cycle);
    REQUIRE(row.size() == 44);
    if (i > 0) CHECK(std::stoll(row[1]) == std::stoll(rows[i - 1][1]) + 1);  // no cycle missed or repeated
    CHECK(std::stoll(row[1]) == e.cycle);
    CHECK(std::stod(row[0]) == Approx(e.time).margin(0.6e-4));
    for (int k = 0; k < 3; ++k) {
      CHECK(std::stod(row[2 + k]) == Approx(e.sample_C[k]).margin(0.6e-4));           // N
      CHECK(std::stod(row[5 + k]) == Approx(e.sample_C[3 + k] * 1e3).margin(0.6e-3));  // N·mm
      CHECK(std::stod(row[9 + k]) == Approx(e.moved_C[k] * 1e3).margin(0.6e-5));      // mm
      CHECK(std::stod(row[12 + k]) == Approx(e.moved_C[3 + k] * 180 / M_PI).margin(0.6e-5));  // deg
      CHECK(std::stod(row[15 + k]) == Approx(e.tool_W[k] * 1e3).margin(0.6e-4));      // mm
    }
    CHECK(std::stod(row[8]) == Approx(e.sample_age * 1e3).margin(0.6e-3));  // ms
    for (int k = 0; k < 6; ++k) CHECK(std::stod(row[38 + k]) == Approx(e.tau[k] * 1e3).margin(0.06));  // N·mm
    // The shoulder and elbow carry the arm's weight in every row: the torques are the motors', not zeros.
    CHECK(std::max(std::abs(std::stod(row[39])), std::abs(std::stod(row[40]))) > 1e3);
    CHECK(std::stoi(row[36]) == e.in_motion);
    if (e.motion == 'd') {
      dwell_ages.insert(row[8]);
      for (int k = 9; k < 15; ++k) CHECK(std::abs(std::stod(row[k])) == 0.0);  // a dwell commands no offset
    }
    if (e.motion == 'j') joint_ages.insert(row[8]);
  }
  // The sensor's 16 ms clock against the 28 ms cycle: a fresh sample's age changes from cycle to cycle. A stale
  // sample repeated (the old rows of dwells and joint moves) would show one age.
  CHECK(dwell_ages.size() > 1);
  CHECK(joint_ages.size() > 1);
}

TEST_CASE("trace: an MCOMPLY and a guarded move start with a # command row in the paper's units",
          "[quick][trace][controller]") {
  RobotSettings settings;
  settings.cell.start_height = 0.060;  // well clear of the block
  World world(settings);
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                           "/armmon-test-trace-command-" + std::to_string(getpid()) + ".csv";
  std::vector<Expected> expected;
  {
    TraceWriter trace(path, settings, world.cell, world.controller);
    MComplyParameters p;
    p.accommodation = accommodation_from_gains((Vector6() << 0.001, 0.001, 0.001, 0, 0, 0).finished());
    p.bias = (Vector6() << 0, 0, 0.010, 0, 0, 0).finished();               // 10 mm/s
    p.threshold = (Vector6() << 0, 0, 30, 0, 0, 0.5).finished();           // 30 N, 500 N·mm
    p.constraint = (Vector6() << 0, 0, 0.020, 0, 0, 0).finished();         // 20 mm
    p.timeout = 0.1;
    trace.start_command(world.cell, MComplyMotion(p, Pose::Identity()));
    run(world, trace, std::make_unique<MComplyMotion>(p, Pose::Identity()), 'm', expected);
    Pose target = world.cell.X_WT_arm();
    target.translation().z() -= 0.002;
    const Vector6 guard = (Vector6() << 0, 0, 5, 0, 0, 0).finished();
    trace.start_command(world.cell, StraightMove(target, guard, Pose::Identity(), 1));
    run(world, trace, std::make_unique<StraightMove>(target, guard, Pose::Identity(), 1), 'g', expected);
    trace.start_command(world.cell, Dwell(0.05));  // no parameters to record: no row
    run(world, trace, std::make_unique<Dwell>(0.05), 'd', expected);
  }
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> commands;
  std::size_t rows = 0;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.rfind("# command ", 0) == 0) {
      commands.push_back(line);
    }
    if (line == trace_columns()) header = true;
    else if (!line.empty() && line[0] != '#') ++rows;
  }
  std::remove(path.c_str());
  CHECK(header);
  CHECK(rows == expected.size());
  REQUIRE(commands.size() == 2);
  INFO(commands[0]);
  CHECK(commands[0].rfind("# command t=", 0) == 0);
  CHECK(commands[0].find(" mcomply gain=#(1 1 1 0 0 0)") != std::string::npos);    // (mm/s)/N
  CHECK(commands[0].find(" bias=#(0 0 10 0 0 0)") != std::string::npos);           // mm/s
  CHECK(commands[0].find(" threshold=#(0 0 30 0 0 500)") != std::string::npos);    // N, N·mm
  CHECK(commands[0].find(" constraint=#(0 0 20 0 0 0)") != std::string::npos);     // mm
  CHECK(commands[0].find(" frame=#(0 0 0 0 0 0)") != std::string::npos);
  CHECK(commands[0].find(" timeout=0.1") != std::string::npos);
  INFO(commands[1]);
  CHECK(commands[1].find(" guarded-move target=#(") != std::string::npos);
  CHECK(commands[1].find(" threshold=#(0 0 5 0 0 0)") != std::string::npos);
  CHECK(commands[1].find(" timeout=1") != std::string::npos);
}
