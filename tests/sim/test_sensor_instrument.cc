// SPDX-License-Identifier: Apache-2.0
// The wrist sensor as an instrument (issue #12.4) and on its own clock (#13.4): samples at the clock's times with
// the wrench interpolated between physics steps, drift and jitter of the clock, calibration gain and cross-talk,
// converter counts, bias drift.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <vector>

#include "sim/sensor_clock.h"
#include "sim/wrist_sensor.h"

using armmon::Matrix6;
using armmon::Vector6;
using namespace armmon::sim;

namespace {

const Eigen::Matrix3d kUpright = Eigen::Matrix3d::Identity();

WristSensorSettings quiet() {
  WristSensorSettings s;
  s.noise_stddev.setZero();
  return s;
}

}  // namespace

TEST_CASE("Sensor clock: rate error and accumulating jitter move the ticks off the nominal grid", "[quick][clock]") {
  const TickClock ideal(0.016, 0.003, 0, ClockSettings{}, Rng(1));
  CHECK(ideal.next() == 0.003);
  TickClock fast(0.016, 0.003, 100e-6, ClockSettings{}, Rng(1));
  for (int k = 0; k < 625; ++k) fast.advance();
  CHECK(fast.next() == Approx(0.003 + 625 * 0.016 * (1 + 100e-6)).margin(1e-12));

  ClockSettings walk{0, 0.2e-3, true}, wobble{0, 0.2e-3, false};
  TickClock a(0.016, 0, 0, walk, Rng(3)), b(0.016, 0, 0, wobble, Rng(3));
  double worst_a = 0, worst_b = 0;
  for (int k = 1; k <= 625; ++k) {
    a.advance();
    b.advance();
    worst_a = std::max(worst_a, std::abs(a.next() - k * 0.016));
    worst_b = std::max(worst_b, std::abs(b.next() - k * 0.016));
  }
  // A walk of 625 steps of 0.2 ms wanders by milliseconds; a wobble stays within a few of its sigma.
  CHECK(worst_a > 1e-3);
  CHECK(worst_b < 1e-3);
  // Determinism: the same stream, the same ticks.
  TickClock c(0.016, 0, 0, walk, Rng(3));
  for (int k = 1; k <= 625; ++k) c.advance();
  CHECK(c.next() == a.next());
}

TEST_CASE("Sensor samples at its clock's own times, the wrench interpolated between physics steps", "[quick][clock]") {
  WristSensorSettings s = quiet();
  s.phase = 0.0043;  // between the 1 ms physics steps
  WristSensor sensor(s);
  Rng rng(1);
  std::vector<SensorSample> taken;
  for (int step = 0; step <= 100; ++step) {
    const double t = step * 0.001;
    Vector6 w = Vector6::Zero();
    w[2] = 1000 * t;  // a ramp: 1 N per ms
    if (sensor.update(t, w, kUpright, rng)) taken.push_back(*sensor.latest_taken());
  }
  REQUIRE(taken.size() == 6);  // 4.3, 20.3, ... 84.3 ms; the 7th would be at 100.3 ms
  for (std::size_t k = 0; k < taken.size(); ++k) {
    const double tick = 0.0043 + 0.016 * static_cast<double>(k);
    CHECK(taken[k].measured_at == Approx(tick).margin(1e-12));
    CHECK(taken[k].available_at == Approx(tick + s.transport_delay).margin(1e-12));
    CHECK(taken[k].wrench_S[2] == Approx(1000 * tick).margin(1e-9));  // the ramp at the tick, not at the step
  }

  // A tick on a step's time reads that step's wrench exactly (the ideal timing stays synchronous).
  WristSensorSettings grid = quiet();
  grid.period = 0.001;
  WristSensor synchronous(grid);
  for (int step = 0; step <= 20; ++step) {
    Vector6 w = Vector6::Zero();
    w[0] = std::sin(step);
    REQUIRE(synchronous.update(step * 0.001, w, kUpright, rng));
    CHECK(synchronous.latest_taken()->wrench_S[0] == w[0]);
    CHECK(synchronous.latest_taken()->measured_at == step * 0.001);
  }
}

TEST_CASE("Sensor as an instrument: calibration gain and cross-talk, converter counts, bias drift", "[quick][instrument]") {
  Vector6 press = Vector6::Zero();
  press[2] = -20;  // a 20 N press along the tool, N
  SECTION("off by default: the reading is the wrench") {
    WristSensor sensor(quiet());
    Rng rng(1);
    sensor.update(0, press, kUpright, rng);
    CHECK(sensor.latest_taken()->wrench_S.isApprox(press, 0));
    CHECK(sensor.count_size().isZero(0));
  }
  SECTION("12 bits over +-120 N: 58.6 mN counts, visible in the readings") {
    WristSensorSettings s = quiet();
    s.converter_bits = 12;
    s.period = 0.001;
    WristSensor sensor(s);
    CHECK(sensor.count_size()[0] == Approx(240.0 / 4096));
    CHECK(sensor.count_size()[3] == Approx(24.0 / 4096));
    Rng rng(1);
    std::set<double> values;
    for (int i = 0; i <= 100; ++i) {
      Vector6 w = press;
      w[2] += 0.001 * i;  // a slow 0.1 N ramp over 100 samples
      sensor.update(i * 0.001, w, kUpright, rng);
      const double fz = sensor.latest_taken()->wrench_S[2];
      const double counts = fz / sensor.count_size()[2];
      CHECK(std::abs(counts - std::round(counts)) < 1e-9);
      CHECK(std::abs(fz - w[2]) <= sensor.count_size()[2] / 2 + 1e-12);
      values.insert(fz);
    }
    CHECK(values.size() <= 3);  // 0.1 N of ramp is under two counts
    CHECK(values.size() >= 2);
  }
  SECTION("gain and cross-talk: a known press reads within the calibration error") {
    WristSensorSettings s = quiet();
    s.calibration(2, 2) = 1.02;   // +2 % gain on fz
    s.calibration(0, 2) = 0.01;   // 1 % of fz shows on fx
    s.calibration(4, 2) = 0.001;  // 1 % of full scale: 0.01 * 12 N·m / 120 N
    WristSensor sensor(s);
    Rng rng(1);
    sensor.update(0, press, kUpright, rng);
    const Vector6 r = sensor.latest_taken()->wrench_S;
    CHECK(r[2] == Approx(-20.4));
    CHECK(r[0] == Approx(-0.2));
    CHECK(r[4] == Approx(-0.02));
    CHECK(std::abs(r[2] - press[2]) <= 0.02 * 20 + 1e-12);
  }
  SECTION("bias drift: the zero walks linearly with time; a tare removes it for a while") {
    WristSensorSettings s = quiet();
    s.bias_drift_rate[1] = 2e-4;  // N/s
    s.period = 0.001;
    WristSensor sensor(s);
    Rng rng(1);
    for (int i = 0; i <= 10000; ++i) sensor.update(i * 0.001, Vector6::Zero(), kUpright, rng);
    CHECK(sensor.latest_taken()->wrench_S[1] == Approx(2e-3).margin(1e-9));  // 10 s of drift
    sensor.tare(1);
    for (int i = 10001; i <= 20000; ++i) sensor.update(i * 0.001, Vector6::Zero(), kUpright, rng);
    CHECK(sensor.latest_taken()->wrench_S[1] == Approx(2e-3).margin(1e-8));  // drifted again since the tare
  }
  SECTION("saturation as before: clipped at the range, flagged") {
    WristSensorSettings s = quiet();
    s.converter_bits = 12;
    WristSensor sensor(s);
    Rng rng(1);
    Vector6 w = Vector6::Zero();
    w[2] = -500;
    sensor.update(0, w, kUpright, rng);
    CHECK(sensor.latest_taken()->saturated);
    CHECK(sensor.latest_taken()->wrench_S[2] == Approx(-120));
  }
}
