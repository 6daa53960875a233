// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/peg_pins.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace armmon::sim::contact {

double pins_distance(const PegPins& pins, const Eigen::Vector3d& p_P, Eigen::Vector3d* normal_P) {
  double best = INFINITY;
  const double reach = pins.peg_radius + pins.length;
  const double half = 0.5 * reach;
  for (int k = 0; k < pins.count; ++k) {
    const double angle = pins.phase + 2 * M_PI * k / pins.count;
    const Eigen::Vector3d u(std::cos(angle), std::sin(angle), 0);
    const Eigen::Vector3d c = -pins.height * Eigen::Vector3d::UnitZ();  // on the peg's axis
    const Eigen::Vector3d q = p_P - c;
    const double a = q.dot(u);
    const Eigen::Vector3d radial = q - a * u;
    const double rho = radial.norm();
    // The rectangle [0, radius] x [0, reach] in (rho, a), centred at (., half) along a.
    const double dr = rho - pins.radius, da = std::abs(a - half) - half;
    double d;
    Eigen::Vector3d n;
    const Eigen::Vector3d e_rho = rho > 1e-15 ? Eigen::Vector3d(radial / rho) : Eigen::Vector3d(u.unitOrthogonal());
    const Eigen::Vector3d e_a = (a >= half ? 1.0 : -1.0) * u;
    if (dr > 0 && da > 0) {
      d = std::hypot(dr, da);
      n = (dr * e_rho + da * e_a) / d;
    } else if (dr > da) {
      d = dr;
      n = e_rho;
    } else {
      d = da;
      n = e_a;
    }
    if (d < best) {
      best = d;
      if (normal_P) *normal_P = n;
    }
  }
  return best;
}

void sample_pins(const PegPins& pins, double sagitta, PegSamples* samples) {
  if (pins.count <= 0) return;
  const double r = pins.radius, R = pins.peg_radius, reach = R + pins.length;
  // Generators 2 pi / n apart: a face between two lies at most r (1 - cos(pi / n)) from the pin.
  const double half_step = std::acos(std::max(-1.0, 1 - sagitta / r));
  const int generators = std::max(8, static_cast<int>(std::ceil(M_PI / half_step)));
  const int rim_points = std::max(generators, static_cast<int>(std::ceil(2 * M_PI * r / samples->spacing)));
  for (int k = 0; k < pins.count; ++k) {
    const double angle = pins.phase + 2 * M_PI * k / pins.count;
    const Eigen::Vector3d u(std::cos(angle), std::sin(angle), 0), v(-std::sin(angle), std::cos(angle), 0);
    const Eigen::Vector3d w = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d c = -pins.height * w;
    // The end face's rim.
    const int begin = static_cast<int>(samples->points_P.size());
    for (int i = 0; i < rim_points; ++i) {
      const double t = 2 * M_PI * i / rim_points;
      samples->points_P.push_back(c + reach * u + r * (std::cos(t) * v + std::sin(t) * w));
    }
    samples->chains.push_back({begin, static_cast<int>(samples->points_P.size()), true});
    // The side's generators, from the peg's side (where the generator at offset s across the pin meets the
    // cylinder of radius R: a = sqrt(R^2 - s_v^2)) to the end face.
    for (int i = 0; i < generators; ++i) {
      const double t = 2 * M_PI * i / generators;
      const double sv = r * std::cos(t), sw = r * std::sin(t);
      const double a0 = std::sqrt(std::max(0.0, R * R - sv * sv));
      const Eigen::Vector3d off = sv * v + sw * w;
      const int first = static_cast<int>(samples->points_P.size());
      const int pieces = std::max(1, static_cast<int>(std::ceil((reach - a0) / samples->straight_spacing)));
      for (int j = 0; j <= pieces; ++j) samples->points_P.push_back(c + off + (a0 + (reach - a0) * j / pieces) * u);
      samples->chains.push_back({first, static_cast<int>(samples->points_P.size()), false});
    }
  }
}

}  // namespace armmon::sim::contact
