// SPDX-License-Identifier: Apache-2.0
// The per-trial perturbation of the cell (issue #13.5, `--perturb none|nominal|wide`; docs/cell.md "Perturbation"):
// the real cell differs from its nominal description, and the strategy knows only the nominal one (`cell-info`).
// This draws values for the models the cell already has (friction, compliance, payload, the sensor as an
// instrument, the hole's chamfer); it is not a second model. Every range is documented in docs/cell.md.
#pragma once

#include <string>

#include "sim/rng.h"
#include "sim/types.h"

namespace armmon::sim {

struct CellSettings;

enum class PerturbLevel { none, nominal, wide };
const char* to_string(PerturbLevel level);
/// "none", "nominal" or "wide"; false for anything else.
bool parse_perturb_level(const std::string& name, PerturbLevel* level);

/// The ranges a level draws from (each uniform; fractions are of the nominal value). SI.
struct PerturbationRanges {
  double friction_low = 0, friction_high = 0;  ///< Coulomb coefficient, absolute (0, 0: the nominal value)
  double compliance = 0;       ///< stiffness scale in 1 +- this
  double payload_mass = 0;     ///< mass scale in 1 +- this
  double com_offset = 0;       ///< m, the payload's centre of mass moves by +-this along each flange axis
  double sensor_gain = 0;      ///< each axis's calibration gain in 1 +- this
  double sensor_crosstalk = 0; ///< each off-diagonal term in +-this, as a fraction of the axes' full scales
  double bias_drift_force = 0;   ///< N/s, each force axis's zero drift in +-this
  double bias_drift_torque = 0;  ///< N·m/s, each torque axis's
  int converter_bits = 0;        ///< the sensor's converter (0: not quantised)
  double hole_chamfer = 0;       ///< m, the chamfer's width changes by +-this (kept at least 0.2 mm)
};
PerturbationRanges perturbation_ranges(PerturbLevel level);

/// What one trial drew. With level none every value is the nominal one (scales 1, offsets 0).
struct Perturbation {
  PerturbLevel level = PerturbLevel::none;
  double friction = 0;                ///< the coefficient used (the nominal one under none)
  double compliance_scale = 1;        ///< every stiffness of the compliance is multiplied by this
  double payload_mass_scale = 1;
  Eigen::Vector3d com_offset_F = Eigen::Vector3d::Zero();  ///< m, in the flange frame
  Matrix6 calibration = Matrix6::Identity();  ///< the sensor's gains and cross-talk
  Vector6 bias_drift_rate = Vector6::Zero();  ///< N/s, N·m/s
  int converter_bits = 0;
  double hole_chamfer = 0;            ///< m, the chamfer used
};

/// Draws a trial's perturbation from `stream` (its own sub-stream of the seed: a fixed number of draws per level,
/// so nothing else shifts). `nominal` gives the values it varies and the sensor's range (for cross-talk).
Perturbation draw_perturbation(PerturbLevel level, const CellSettings& nominal, Rng stream);

/// Applies a drawn perturbation to the settings the physics is built from. The ONE place the compliance is scaled
/// (the grasp, the sensor's structure and the servo's stiffness together): when the compliance model changes,
/// re-point the scale here.
void apply_perturbation(const Perturbation& perturbation, CellSettings* actual);

}  // namespace armmon::sim
