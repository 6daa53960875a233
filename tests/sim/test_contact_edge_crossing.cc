// SPDX-License-Identifier: Apache-2.0
// An edge of one body pressing an edge of the other (issue #11, round trial 7 of the exact library campaign): a peg
// leaning 24.6° in the hole's mouth, its chamfer's foot rim across both flanks of the hole's lower rim. Each
// crossing is an edge against an edge, whose normal is the edges' common normal; the engine's contacts there are
// checked against finite differences of the exact penetration (the hole's true rim, densely sampled, in the
// peg's exact distance). Reporting the nearer face's normal instead (the peg's side: nearly horizontal on both
// flanks, so nearly opposite) read as a squeeze the solver could not resolve.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "sim/contact/extruded_hole.h"
#include "sim/contact/peg_distance.h"
#include "sim/contact/peg_hole_contact.h"
#include "sim/shape.h"

using namespace armmon::sim;
using namespace armmon::sim::contact;

namespace {

// The cell of that trial: the 25 mm round peg (1.5 mm tip chamfer), 0.25 mm clearance, its perturbed 1.569 mm
// hole chamfer; the peg's pose in K 0.67 s into orientation part 2, as the cell gave it to the engine.
constexpr double kPeg = 0.025, kClearance = 0.25e-3, kChamfer = 1.569061887e-3, kTip = 1.5e-3, kLength = 0.080;

Eigen::Isometry3d leaning_pose() {
  Eigen::Isometry3d X_KP = Eigen::Isometry3d::Identity();
  X_KP.linear() = Eigen::Quaterniond(-0.0038347329272, 0.976971249646, -0.0169450171122, -0.21266249924)
                      .normalized()
                      .toRotationMatrix();
  X_KP.translation() = Vec3(-0.00458060173, 0.000159666235, -0.00248876533);
  return X_KP;
}

// The hole's lower rim (radius R at z = -chamfer) between two angles: its deepest point in the peg, by dense
// samples and a ternary search about the best (the distance is smooth along the rim there).
double rim_depth(const PegDistance& peg, const Eigen::Isometry3d& X_KP, double radius, double from, double to) {
  const Eigen::Isometry3d X_PK = X_KP.inverse();
  auto at = [&](double a) { return peg.distance(X_PK * Vec3(radius * std::cos(a), radius * std::sin(a), -kChamfer), nullptr); };
  const int n = 20000;
  int best = 0;
  for (int k = 1; k <= n; ++k)
    if (at(from + (to - from) * k / n) < at(from + (to - from) * best / n)) best = k;
  double lo = from + (to - from) * std::max(0, best - 1) / n, hi = from + (to - from) * std::min(n, best + 1) / n;
  for (int k = 0; k < 100; ++k) {
    const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
    if (at(a) < at(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  return at(0.5 * (lo + hi));
}

}  // namespace

TEST_CASE("exact contact: an edge crossing an edge gets the edges' common normal and their separation",
          "[quick][contact]") {
  const Section peg_section = Section::make(Circle{kPeg});
  const double radius = 0.5 * kPeg + kClearance;
  auto hole = std::make_shared<ExtrudedHole>(Outline::from_section(peg_section.offset(kClearance)), 0.025, kChamfer,
                                             0.06, 0.05);
  ContactSettings settings;
  settings.threshold = kClearance / 4;  // as the cell sets it
  PegHoleContact engine(hole, peg_section, kLength, kTip, settings);
  const Eigen::Isometry3d X_KP = leaning_pose();
  ContactSet set;
  REQUIRE(engine.collide(X_KP, &set) > 0);
  // What a chord may lie inside a rim of radius r between two samples 1 mm apart: its sagitta.
  const double sagitta = settings.sample_spacing * settings.sample_spacing / (8 * (0.5 * kPeg));

  // Each flank: the rim's deepest penetration and its gradient in the peg's translation (central differences),
  // which is the contact's normal times its length: the separation is the depth over that length.
  struct Flank {
    double from, to;  // rad, round the rim
    double sign;      // of K's y there
  };
  for (const Flank& f : {Flank{M_PI / 2, M_PI / 2 + 0.5, 1}, Flank{1.33 * M_PI, 1.5 * M_PI, -1}}) {
    const double depth = rim_depth(engine.peg(), X_KP, radius, f.from, f.to);
    Vec3 gradient;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Eigen::Isometry3d plus = X_KP, minus = X_KP;
      plus.translation()[i] += h;
      minus.translation()[i] -= h;
      gradient[i] = (rim_depth(engine.peg(), plus, radius, f.from, f.to) -
                     rim_depth(engine.peg(), minus, radius, f.from, f.to)) / (2 * h);
    }
    const Vec3 normal = gradient.normalized();
    const double separation = depth / gradient.norm();
    INFO("flank y " << f.sign << ": rim depth " << depth * 1e6 << " um, separation " << separation * 1e6
                    << " um along " << normal.transpose());
    REQUIRE(separation < -30e-6);  // the crossing penetrates (by more than clearance / 10)
    int checked = 0;
    for (int g = 0; g < set.manifolds; ++g) {
      for (int k = 0; k < set.count[g]; ++k) {
        const ContactPoint& c = set.points[g][k];
        // The crossings: points refined on a chord (ids past each side's samples, peg_hole_contact.h), this flank's.
        const int np = engine.peg_samples(), nb = engine.block_samples();
        const bool crossing = (c.id >= np && c.id < 2 * np) || c.id >= 2 * np + nb;
        if (!crossing || c.on_block_K.y() * f.sign <= 0) continue;
        ++checked;
        INFO("contact " << c.id << ": " << c.distance * 1e6 << " um along " << c.normal_K.transpose());
        CHECK(c.normal_K.dot(normal) > std::cos(3 * M_PI / 180));
        CHECK(std::abs(c.distance - separation) <= sagitta);
      }
    }
    CHECK(checked >= 1);
  }
}
