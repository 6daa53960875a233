// SPDX-License-Identifier: Apache-2.0
// A bayonet peg's radial pins: short cylinders standing out of a round peg's side, their axes radial in the plane
// z = -height of the peg's frame P (tip face at z = 0, +z out of the tip). Their exact signed distance and the
// points the contact engine samples on them. SI units (m, rad).
//
// Pin k's axis runs along u_k = (cos(phase + 2 pi k / count), sin(...), 0) from the peg's axis to its end face at
// radius peg_radius + length; its section is a disc of `radius`. Each pin is a capped cylinder, whose distance is
// the 2-D distance in (rho, a) (rho from the pin's axis, a along it) to the rectangle [0, radius] x [0, reach]:
// exact inside and outside.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sim/contact/peg_samples.h"

namespace armmon::sim::contact {

struct PegPins {
  int count = 0;         ///< 0: a plain peg
  double radius = 0;     ///< m, the pin's section
  double length = 0;     ///< m, how far the pin's end face stands out of the peg's side
  double height = 0;     ///< m, the pins' axes above the tip face (P's z = -height)
  double phase = 0;      ///< rad, pin 0's direction in P's xy from +x
  double peg_radius = 0;  ///< m, the round peg's radius (where the pins stand out of)
};

/// Signed distance (m) at p_P to the nearest pin, positive outside, and its unit gradient (out of the pin); +inf
/// without pins. No allocation.
double pins_distance(const PegPins& pins, const Eigen::Vector3d& p_P, Eigen::Vector3d* normal_P);

/// Appends the pins' samples to `samples` (its spacings as set): per pin, the rim of its end face, and straight
/// chains along its side's generators from where they leave the peg's side to the end face, enough of them that
/// a flat face between two generators lies within `sagitta` (m) of the pin (a pin on its side touches a flat face
/// along a generator, which is no edge: the sampled ones stand in for it, off by at most the sagitta).
void sample_pins(const PegPins& pins, double sagitta, PegSamples* samples);

}  // namespace armmon::sim::contact
