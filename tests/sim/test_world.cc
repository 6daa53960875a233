// SPDX-License-Identifier: Apache-2.0
// The world a trial runs in (issue #13.1, 13.2, 13.5): the home start and the drawn block pose, the vision system's
// persistent error and per-call noise, the perturbation and what stays nominal, and that all of it is seeded.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "daemon/control/control_loop.h"
#include "daemon/control/shape_syntax.h"
#include "sim/cell.h"
#include "sim/puma_kinematics.h"
#include "sim/vision_system.h"
#include "sim/world_layout.h"
#include "sim/world_perturbation.h"

using namespace armmon;

namespace {

sim::CellSettings trial_cell(std::uint64_t seed) {
  sim::CellSettings s;
  s.seed = seed;
  s.start = sim::StartPose::home;
  s.block = sim::BlockPlacement::drawn;
  return s;
}

double yaw_of(const Pose& X) { return std::atan2(X.rotation()(1, 0), X.rotation()(0, 0)); }

}  // namespace

TEST_CASE("the home start: clear of the work, the same for every block pose", "[quick][world]") {
  for (std::uint64_t seed : {1, 2, 3}) {
    const sim::Cell cell(trial_cell(seed));
    const Pose X_WT = cell.X_WT_arm();
    const Pose home = sim::home_tool_pose(cell.settings().hole_top_W);
    CHECK((X_WT.translation() - home.translation()).norm() < 1e-9);
    // Well clear: at least 150 mm from the block region's nearest point and 200 mm above the top face.
    const Eigen::Vector3d d = X_WT.translation() - cell.settings().hole_top_W;
    CHECK(std::abs(d.y()) - sim::kBlockRegionHalfSize > 0.15);
    CHECK(d.z() > 0.2);
    // Far from the hole: the arm does not start over it.
    CHECK((X_WT.translation() - cell.X_WH().translation()).head<2>().norm() > 0.15);
  }
}

TEST_CASE("the block's pose is drawn per trial over the documented region, from its own stream", "[quick][world]") {
  const Eigen::Vector3d centre = sim::CellSettings{}.hole_top_W;
  double min_x = 1, max_x = -1, min_y = 1, max_y = -1, max_yaw = 0;
  std::set<long> yaws;
  const double period = sim::Section::make(sim::CellSettings{}.peg_shape).symmetry_angle();  // circle: 0
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    const sim::BlockPose b = sim::draw_block_pose(centre, period, sim::Rng(seed).derive(7));
    const Eigen::Vector3d d = b.hole_top_W - centre;
    CHECK(d.z() == 0);
    min_x = std::min(min_x, d.x());
    max_x = std::max(max_x, d.x());
    min_y = std::min(min_y, d.y());
    max_y = std::max(max_y, d.y());
    CHECK(b.yaw >= 0);
    CHECK(b.yaw < 2 * M_PI);
    max_yaw = std::max(max_yaw, b.yaw);
  }
  // Covers the 120 x 120 mm square (at least 100 x 100 mm, the floor).
  CHECK(max_x - min_x > 0.110);
  CHECK(max_y - min_y > 0.110);
  CHECK(max_x <= sim::kBlockRegionHalfSize);
  CHECK(min_x >= -sim::kBlockRegionHalfSize);
  CHECK(max_yaw > 1.9 * M_PI);

  // A square's yaw over its whole symmetry period, 90 degrees.
  const double square = sim::Section::make(daemon::parse_shape("square")).symmetry_angle();
  REQUIRE(square == Approx(M_PI / 2));
  double square_max = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const double yaw = sim::draw_block_pose(centre, square, sim::Rng(seed)).yaw;
    CHECK(yaw < square);
    square_max = std::max(square_max, yaw);
  }
  CHECK(square_max > 0.95 * square);

  // In the cell: the true hole is where the draw put it; another seed puts it elsewhere; the same seed the same.
  const sim::Cell a(trial_cell(5)), b(trial_cell(5)), c(trial_cell(6));
  CHECK(a.X_WH().isApprox(b.X_WH(), 0));
  CHECK_FALSE(a.X_WH().isApprox(c.X_WH(), 1e-6));
  CHECK((a.X_WH().translation() - a.drawn().block.hole_top_W).norm() < 1e-12);
  CHECK(std::abs(std::remainder(yaw_of(a.X_WH()) - a.drawn().block.yaw, 2 * M_PI)) < 1e-9);
  // The fixed placement keeps the settings' pose.
  sim::CellSettings fixed = trial_cell(5);
  fixed.block = sim::BlockPlacement::fixed;
  CHECK((sim::Cell(fixed).X_WH().translation() - fixed.hole_top_W).norm() < 1e-12);
}

TEST_CASE("the vision system: one persistent error per trial plus a small per-call noise", "[quick][world]") {
  sim::CellSettings settings = trial_cell(3);
  sim::Cell cell(settings);
  const Pose truth = cell.X_WH();
  const sim::VisionError e = cell.drawn().vision;
  CHECK(std::hypot(e.x, e.y) <= settings.vision.position_error_radius);
  CHECK(std::abs(e.yaw) <= settings.vision.yaw_error);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double mean_yaw = 0;
  const int n = 400;
  double spread = 0;
  for (int i = 0; i < n; ++i) {
    const Pose E = truth.inverse() * cell.locate_hole();
    // In H (z into the hole, x along K's x, y against K's y): the error in K's axes is (x, -y), yaw -yaw.
    const Eigen::Vector2d p(E.translation().x(), -E.translation().y());
    mean += p / n;
    mean_yaw += -yaw_of(E) / n;
    spread = std::max(spread, (p - Eigen::Vector2d(e.x, e.y)).norm());
  }
  // Averaging finds the persistent error, not the truth.
  CHECK((mean - Eigen::Vector2d(e.x, e.y)).norm() < 0.05e-3);
  CHECK(std::abs(mean_yaw - e.yaw) < 0.05 * M_PI / 180);
  // Per-call noise of 0.2 mm per axis: no call is more than ~5 sigma off the persistent error, some are 0.3 mm off.
  CHECK(spread < 1.2e-3);
  CHECK(spread > 0.3e-3);
  // The same seed, the same first estimate; the scaled bound scales the same error.
  sim::Cell same(settings);
  CHECK(same.locate_hole().isApprox(sim::Cell(settings).locate_hole(), 0));
  const sim::VisionError half = same.vision().scaled(settings.vision.position_error_radius / 2, settings.vision.yaw_error / 2);
  CHECK(half.x == Approx(e.x / 2));
  CHECK(half.yaw == Approx(e.yaw / 2));
}

TEST_CASE("the vision error's distributions: uniform within the bound, Gaussian with sigma = bound / 3", "[quick][world]") {
  sim::VisionSettings v;
  int beyond_uniform = 0, beyond_gaussian = 0;
  double sum_sq_x = 0, worst_uniform = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    sim::VisionSettings u = v, g = v;
    g.model = sim::VisionErrorModel::gaussian;
    const sim::Rng r(static_cast<std::uint64_t>(i) + 1);
    const sim::VisionError a = sim::VisionSystem(u, r.derive(1), r.derive(2)).error();
    const sim::VisionError b = sim::VisionSystem(g, r.derive(1), r.derive(2)).error();
    worst_uniform = std::max(worst_uniform, std::hypot(a.x, a.y));
    if (std::hypot(a.x, a.y) > v.position_error_radius || std::abs(a.yaw) > v.yaw_error) ++beyond_uniform;
    if (std::hypot(b.x, b.y) > v.position_error_radius) ++beyond_gaussian;
    sum_sq_x += b.x * b.x;
  }
  CHECK(beyond_uniform == 0);
  CHECK(worst_uniform > 0.99 * v.position_error_radius);
  CHECK(std::sqrt(sum_sq_x / n) == Approx(v.position_error_radius / 3).epsilon(0.03));
  // Radius beyond 3 sigma of a 2-D Gaussian: exp(-9/2) = 1.1 %.
  CHECK(static_cast<double>(beyond_gaussian) / n == Approx(std::exp(-4.5)).epsilon(0.15));
}

TEST_CASE("the perturbation: drawn within the documented ranges, the physics moved, the nominal cell unchanged",
          "[quick][world]") {
  SECTION("none draws nothing") {
    const sim::Perturbation p = sim::draw_perturbation(sim::PerturbLevel::none, sim::CellSettings{}, sim::Rng(1));
    CHECK(p.friction == sim::CellSettings{}.friction);
    CHECK(p.compliance_scale == 1);
    CHECK(p.calibration.isIdentity(0));
    CHECK(p.converter_bits == 0);
  }
  SECTION("nominal and wide stay in their ranges") {
    for (auto level : {sim::PerturbLevel::nominal, sim::PerturbLevel::wide}) {
      const sim::PerturbationRanges r = sim::perturbation_ranges(level);
      double lo = 1, hi = 0;
      for (std::uint64_t seed = 1; seed <= 300; ++seed) {
        const sim::Perturbation p = sim::draw_perturbation(level, sim::CellSettings{}, sim::Rng(seed));
        CHECK(p.friction >= r.friction_low);
        CHECK(p.friction < r.friction_high);
        CHECK(std::abs(p.compliance_scale - 1) <= r.compliance);
        CHECK(std::abs(p.payload_mass_scale - 1) <= r.payload_mass);
        CHECK(p.com_offset_F.cwiseAbs().maxCoeff() <= r.com_offset);
        CHECK((p.calibration.diagonal().array() - 1).abs().maxCoeff() <= r.sensor_gain);
        CHECK(std::abs(p.hole_chamfer - sim::CellSettings{}.hole_chamfer) <= r.hole_chamfer + 1e-15);
        CHECK(p.converter_bits == 12);
        lo = std::min(lo, p.compliance_scale);
        hi = std::max(hi, p.compliance_scale);
      }
      CHECK(hi - lo > 1.8 * r.compliance);  // the draws fill the range
    }
    const sim::PerturbationRanges nominal = sim::perturbation_ranges(sim::PerturbLevel::nominal);
    CHECK(nominal.friction_low == 0.15);
    CHECK(nominal.friction_high == 0.5);
    CHECK(nominal.compliance == 0.30);
    CHECK(nominal.payload_mass == 0.20);
    CHECK(nominal.com_offset == 5e-3);
    CHECK(nominal.sensor_gain == 0.02);
    CHECK(nominal.sensor_crosstalk == 0.01);
    CHECK(nominal.hole_chamfer == 0.5e-3);
  }
  SECTION("the cell's physics runs on the drawn values; settings() and cell-info stay nominal") {
    sim::CellSettings s = trial_cell(11);
    s.perturb = sim::PerturbLevel::nominal;
    const sim::Cell cell(s);
    const sim::Perturbation& p = cell.drawn().perturbation;
    CHECK(cell.actual_settings().friction == p.friction);
    CHECK(cell.actual_settings().compliance.stiffness().isApprox(s.compliance.stiffness() * p.compliance_scale, 1e-12));
    CHECK(cell.actual_settings().arm.servo_natural_frequency ==
          Approx(s.arm.servo_natural_frequency * std::sqrt(p.compliance_scale)));
    CHECK(cell.actual_settings().payload_mass == Approx(s.payload_mass * p.payload_mass_scale));
    CHECK(cell.actual_settings().hole_chamfer == p.hole_chamfer);
    CHECK(cell.actual_settings().sensor.converter_bits == 12);
    CHECK(cell.settings().friction == s.friction);
    CHECK(cell.settings().compliance.stiffness() == s.compliance.stiffness());
    CHECK(cell.settings().arm.servo_natural_frequency == s.arm.servo_natural_frequency);
    CHECK(cell.settings().payload_mass == s.payload_mass);
    CHECK(cell.settings().hole_chamfer == s.hole_chamfer);
    // Payload compensation knows the nominal payload, as a real cell's calibration would.
    CHECK(cell.sensor().settings().payload_mass == s.payload_mass);
  }
}

TEST_CASE("sub-streams: switching the perturbation or the vision model does not move the block, and back",
          "[quick][world]") {
  sim::CellSettings a = trial_cell(21), b = a;
  b.perturb = sim::PerturbLevel::wide;
  b.vision.model = sim::VisionErrorModel::gaussian;
  const sim::Cell ca(a), cb(b);
  CHECK(ca.X_WH().isApprox(cb.X_WH(), 0));
  CHECK(ca.drawn().sensor_rate_error == cb.drawn().sensor_rate_error);
  sim::CellSettings c = a;
  c.block = sim::BlockPlacement::fixed;
  CHECK(sim::Cell(c).drawn().vision.x == ca.drawn().vision.x);
}
