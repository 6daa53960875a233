// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/peg_distance.h"

#include "sim/contact/profile.h"

namespace armmon::sim::contact {

PegDistance::PegDistance(const Section& section, double length, double tip_chamfer)
    : outline_(Outline::from_section(section)), length_(length), chamfer_(tip_chamfer) {
  if (!(length > tip_chamfer && tip_chamfer >= 0)) throw ShapeError("peg: length must exceed tip_chamfer >= 0");
}

PegDistance::PegDistance(const Section& section, double length, double tip_chamfer, const PegPins& pins)
    : PegDistance(section, length, tip_chamfer) {
  pins_ = pins;
}

PegDistance::PegDistance(const Section& section, double length, double tip_chamfer, const PegPins& pins,
                         const PegThread& thread)
    : PegDistance(section, length, tip_chamfer, pins) {
  thread_ = thread;
}

double PegDistance::distance(const Eigen::Vector3d& p_P, Eigen::Vector3d* normal_P) const {
  return distance(p_P, normal_P, nullptr);
}

double PegDistance::distance(const Eigen::Vector3d& p_P, Eigen::Vector3d* normal_P, OutlineDistance* outline_P) const {
  if (thread_.threaded()) return threaded_peg_distance(thread_, p_P, normal_P);
  const OutlineDistance d2 = outline_.distance(p_P.head<2>());
  if (outline_P) *outline_P = d2;
  // In (w, z), w = -d: going deeper into the outline is going against its outward normal.
  const ProfileDistance d = peg_profile(-d2.distance, p_P.z(), length_, chamfer_);
  if (normal_P) {
    normal_P->x() = -d.gradient.x() * d2.normal.x();
    normal_P->y() = -d.gradient.x() * d2.normal.y();
    normal_P->z() = d.gradient.y();
  }
  if (pins_.count > 0) {
    Eigen::Vector3d n;
    const double pin = pins_distance(pins_, p_P, normal_P ? &n : nullptr);
    if (pin < d.distance) {
      if (normal_P) *normal_P = n;
      return pin;
    }
  }
  return d.distance;
}

}  // namespace armmon::sim::contact
