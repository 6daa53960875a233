// SPDX-License-Identifier: Apache-2.0
// Faults in the cell (docs/faults.md): each injected fault ends the running motion with a protective stop of its
// own cause, at the first controller cycle after its detection, and the arm holds; in a run without faults no
// detector fires.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <thread>
#include <tuple>

#include "daemon/control/arm_monitor.h"
#include "daemon/control/control_loop.h"
#include "daemon/control/fault_injection.h"
#include "daemon/control/val_motions.h"
#include "tests/control/world_runner.h"

using namespace armmon;
using namespace armmon::daemon;

namespace {

constexpr double kFaultAt = 0.3;  // s

RobotSettings faulty(FaultInjection::Kind kind, const TimingSettings& timing = paper_timing()) {
  RobotSettings s;
  s.cell.start_height = 0.060;  // free space
  s.timing = timing;
  s.fault = FaultInjection{kind, kFaultAt};
  return s;
}

// Sideways at 5 mm/s in free air, for up to 2 s.
std::unique_ptr<Motion> sideways() {
  MComplyParameters p;
  p.bias << 0.005, 0, 0, 0, 0, 0;
  p.timeout = 2;
  return std::make_unique<MComplyMotion>(p, Pose::Identity());
}

// The stop came at the first cycle after the detection: no later than one ALTER period, plus one physics step (a
// cycle runs at the first step at or after its tick) and the controller clock's jitter (0.1 ms sigma: 1 ms bound).
void check_stop(World& world, const Completion& c, ProtectiveCause cause, double detected_by) {
  INFO("cause " << to_string(c.cause) << " detail " << c.detail << " detected " << c.detected_at << " end "
                << c.end_time);
  CHECK(c.outcome == Outcome::protective_stop);
  CHECK(c.cause == cause);
  CHECK(c.detected_at >= kFaultAt - 1e-9);
  CHECK(c.detected_at <= detected_by);
  CHECK(c.end_time >= c.detected_at - 1e-9);
  const double jitter = world.settings.timing.controller_clock.jitter_stddev > 0 ? 1e-3 : 0;
  CHECK(c.end_time - c.detected_at <= world.controller.period() + world.cell.physics_step() + jitter + 1e-9);
  CHECK(world.controller.latched_stop().cause == cause);
  // The arm holds where the stop left it.
  const Pose stopped = world.controller.X_WT_command();
  test::hold(world, 0.2);
  CHECK((world.controller.X_WT_command().translation() - stopped.translation()).norm() < 1e-12);
}

}  // namespace

TEST_CASE("fault: a sensor dropout is a protective stop, sensor-dropout", "[sim][faults]") {
  World world(faulty(FaultInjection::Kind::dropout));
  const Completion c = test::run_motion(world, sideways());
  // The last sample came at most a period before the fault; the rule: older than the delay and 3 periods.
  check_stop(world, c, ProtectiveCause::sensor_dropout, kFaultAt + 0.002 + 4 * 0.016 + 0.002);
  // Not cleared while no sample comes.
  CHECK_THAT(world.controller.clear_protective_stop(), Catch::Contains("still there"));
}

TEST_CASE("fault: a stuck sensor is a protective stop, sensor-stuck", "[sim][faults]") {
  World world(faulty(FaultInjection::Kind::stuck));
  const Completion c = test::run_motion(world, sideways());
  // The fifth repeat of the sample before the fault, after its delay.
  check_stop(world, c, ProtectiveCause::sensor_stuck, kFaultAt + 6 * 0.016 + 0.002 + 0.002);
  CHECK_THAT(world.controller.clear_protective_stop(), Catch::Contains("still there"));
}

TEST_CASE("fault: a spike is a protective stop, sensor-spike", "[sim][faults]") {
  World world(faulty(FaultInjection::Kind::spike));
  const Completion c = test::run_motion(world, sideways());
  // Known when the sample after the spike comes back: two periods after the fault, plus the delay.
  check_stop(world, c, ProtectiveCause::sensor_spike, kFaultAt + 2 * 0.016 + 0.002 + 0.002);
  // A single sample: gone at once.
  CHECK(world.controller.clear_protective_stop().empty());
}

TEST_CASE("fault: NaN samples are a protective stop, sensor-nan", "[sim][faults]") {
  World world(faulty(FaultInjection::Kind::nan));
  const Completion c = test::run_motion(world, sideways());
  check_stop(world, c, ProtectiveCause::sensor_nan, kFaultAt + 0.016 + 0.002 + 0.002);
  CHECK_FALSE(world.controller.clear_protective_stop().empty());
}

TEST_CASE("fault: a controller cycle that overruns its period is a protective stop, cycle-overrun", "[sim][faults]") {
  World world(faulty(FaultInjection::Kind::overrun));
  const Completion c = test::run_motion(world, sideways());
  // The cycle at or after the fault takes 2.5 periods: the one after it starts half a period late.
  check_stop(world, c, ProtectiveCause::cycle_overrun, kFaultAt + 0.028 + 2.5 * 0.028 + 0.002);
  CHECK(c.end_time == c.detected_at);  // the controller sees it at the late cycle itself
  CHECK(world.controller.clear_protective_stop().empty());
}

TEST_CASE("fault: under ideal timing the stop comes within the 1 ms cycle", "[sim][faults]") {
  for (auto kind : {FaultInjection::Kind::dropout, FaultInjection::Kind::stuck, FaultInjection::Kind::spike,
                    FaultInjection::Kind::nan, FaultInjection::Kind::overrun}) {
    INFO(to_string(kind));
    World world(faulty(kind, ideal_timing()));
    const Completion c = test::run_motion(world, sideways());
    CHECK(c.outcome == Outcome::protective_stop);
    CHECK(c.detected_at >= kFaultAt - 1e-9);
    CHECK(c.end_time - c.detected_at <= 0.001 + 1e-9);
  }
}

TEST_CASE("fault: a guarded move stops on a sensor fault too", "[sim][faults]") {
  World world(faulty(FaultInjection::Kind::nan));
  const Pose target = world.controller.X_WT_command() * Pose(Eigen::Translation3d(0.04, 0, 0));
  const Completion c = test::run_motion(
      world, std::make_unique<StraightMove>(target, (Vector6() << 0, 0, 30, 0, 0, 0).finished(), Pose::Identity()));
  CHECK(c.outcome == Outcome::protective_stop);
  CHECK(c.cause == ProtectiveCause::sensor_nan);
}

TEST_CASE("fault: an outside stop (the server's sandbox-lost) ends the motion at its next cycle", "[quick][faults]") {
  RobotSettings s;
  s.cell.start_height = 0.060;
  ControlLoop loop(s);
  auto done = loop.start_motion([](World&) -> std::unique_ptr<Motion> {
    MComplyParameters p;
    p.bias << 0.005, 0, 0, 0, 0, 0;
    p.timeout = 60;  // sideways(), but outlasting a descheduled test thread
    return std::make_unique<MComplyMotion>(p, Pose::Identity());
  });
  // Asked between two steps on the control thread, so its simulated time is known (a test thread may be
  // descheduled for many fast-paced cycles between any two of its own calls).
  const MotionId id = loop.last_motion_id();
  const auto [asked, period, step] = loop.post([&loop, id](World& w) {
                                           loop.protective_stop_through(id, ProtectiveCause::sandbox_lost);
                                           return std::make_tuple(w.cell.time(), w.controller.period(),
                                                                  w.cell.physics_step());
                                         }).get();
  const Completion c = done.get();
  CHECK(c.outcome == Outcome::protective_stop);
  CHECK(c.cause == ProtectiveCause::sandbox_lost);
  CHECK(c.end_time >= asked);
  const double jitter = s.timing.controller_clock.jitter_stddev > 0 ? 1e-3 : 0;  // as check_stop's
  CHECK(c.end_time - asked <= period + step + jitter + 1e-9);
  // The next motion is not touched (once the stop is cleared).
  loop.post([](World& w) { return w.controller.clear_protective_stop(); }).get();
  auto next = loop.start_motion([](World&) { return sideways(); });
  CHECK(next.get().outcome == Outcome::timeout);
}

TEST_CASE("fault: at real-time pace a control thread that falls behind stops the motion, cycle-overrun",
          "[quick][faults]") {
  RobotSettings s;
  s.cell.start_height = 0.060;
  s.pace = Pace::realtime;
  s.realtime_priority = 0;
  ControlLoop loop(s);
  auto done = loop.start_motion([](World&) { return sideways(); });
  // Stall the control thread past kMaxBehind (100 ms) while the motion runs: tasks run between its steps.
  loop.post([](World&) { std::this_thread::sleep_for(std::chrono::milliseconds(250)); }).get();
  const Completion c = done.get();
  CHECK(c.outcome == Outcome::protective_stop);
  CHECK(c.cause == ProtectiveCause::cycle_overrun);
  CHECK(loop.overruns() >= 1);
}

TEST_CASE("fault: parsing --inject-fault", "[quick][faults]") {
  const FaultInjection f = parse_fault_injection("stuck@1.25");
  CHECK(f.kind == FaultInjection::Kind::stuck);
  CHECK(f.at == 1.25);
  CHECK(describe(f) == "stuck@1.25");
  CHECK_THROWS_WITH(parse_fault_injection("melt@1"), Catch::Contains("kind 'melt'"));
  CHECK_THROWS_WITH(parse_fault_injection("nan"), Catch::Contains("KIND@SECONDS"));
  CHECK_THROWS_WITH(parse_fault_injection("nan@-1"), Catch::Contains(">= 0"));
  CHECK_THROWS_WITH(parse_fault_injection("nan@x"), Catch::Contains("time 'x'"));
}

namespace {
// Runs steps of `world` with a motion, failing on any flag of the sensor watch.
void check_no_flag_over(World& world, std::unique_ptr<Motion> motion, double seconds) {
  ProtectiveCause seen = ProtectiveCause::none;
  const Completion c = test::run_motion(world, std::move(motion), [&] {
    if (seen == ProtectiveCause::none) seen = world.controller.sensor_watch().flagged();
  }, seconds);
  INFO("flag " << to_string(seen) << "; ended " << to_string(c.outcome) << " " << to_string(c.cause));
  CHECK(seen == ProtectiveCause::none);
  CHECK(c.cause == ProtectiveCause::none);
}
}  // namespace

TEST_CASE("fault: no detector fires in free air with the quantised, perturbed sensor", "[sim][faults]") {
  for (std::uint64_t seed : {1, 2, 3}) {
    INFO("seed " << seed);
    RobotSettings s;
    s.cell.start_height = 0.060;
    s.cell.perturb = sim::PerturbLevel::nominal;  // 12-bit counts: the stuck rule's hardest case
    s.cell.seed = seed;
    World world(s);
    MComplyParameters still;  // holds the arm for 10 s: any flag would stop it
    still.timeout = 10;
    check_no_flag_over(world, std::make_unique<MComplyMotion>(still, Pose::Identity()), 11);
  }
}

TEST_CASE("fault: no detector fires in the paper's insertion, impact on the bottom included", "[sim][faults]") {
  RobotSettings settings;
  World world(settings);
  const Pose hole = world.cell.locate_hole(1.5e-3, 2 * M_PI / 180);
  const Pose above = hole * Eigen::Translation3d(0, 0, -0.030);
  test::run_motion(world, std::make_unique<StraightMove>(above, Vector6::Zero(), Pose::Identity()));
  test::hold(world, 0.25);
  world.cell.sensor().tare(6);
  check_no_flag_over(world, std::make_unique<MComplyMotion>(test::paper_command(30, 20), Pose::Identity()), 25);
  CHECK(world.controller.last_completion().outcome == Outcome::force);
}
