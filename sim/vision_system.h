// SPDX-License-Identifier: Apache-2.0
// The vision system that locates the block's hole (paper §IV: "about 1/4 inch linear displacement and 4 or 5
// degrees angular displacement"; docs/cell.md "The vision system").
//
// A real camera's error is mostly systematic: calibration, lens distortion, lighting, the block's edges. So per
// trial the system draws ONE error (position in the block's plane and yaw about the hole's axis) and every
// estimate carries it, plus a small per-call noise (the pixel noise of a fresh image). Looking again helps a
// little; averaging cannot find the truth.
#pragma once

#include <string>

#include "sim/rng.h"
#include "sim/types.h"

namespace armmon::sim {

/// How the persistent error is distributed within its bound.
enum class VisionErrorModel {
  uniform,   ///< position uniform in a disc of the bound's radius, yaw uniform in +-its bound (never beyond)
  gaussian,  ///< each of x, y, yaw Gaussian with sigma = bound / 3 (1.1 % of position errors lie beyond the bound)
};
const char* to_string(VisionErrorModel model);
/// "uniform" or "gaussian"; false for anything else.
bool parse_vision_error_model(const std::string& name, VisionErrorModel* model);

/// The vision system's error model (SI).
struct VisionSettings {
  double position_error_radius = 6.35e-3;  ///< m: the paper's 1/4 inch
  double yaw_error = 5.0 * M_PI / 180.0;   ///< rad: the paper's "4 or 5 degrees"
  VisionErrorModel model = VisionErrorModel::uniform;
  /// Per call, Gaussian on each of x and y (m) and on yaw (rad): about a pixel of a 512-pixel image over a 100 mm
  /// field (0.2 mm), and the yaw that much noise gives along a 50 mm edge seen at a few points (0.2 degrees).
  double position_noise_stddev = 0.2e-3;
  double yaw_noise_stddev = 0.2 * M_PI / 180.0;
};

/// The trial's persistent error, in the block's frame K (x, y in its top face; yaw about its z).
struct VisionError {
  double x = 0, y = 0;  ///< m
  double yaw = 0;       ///< rad
};

class VisionSystem {
 public:
  /// Draws the persistent error from `persistent` (four draws, whatever the model) and keeps `noise` for the
  /// per-call noise, so the error does not depend on how often it is asked.
  VisionSystem(const VisionSettings& settings, Rng persistent, Rng noise);

  /// The trial's persistent error at the settings' bounds.
  VisionError error() const { return scaled(settings_.position_error_radius, settings_.yaw_error); }
  /// The same error scaled to other bounds (m, rad): the same camera, better placed (the paper's round-peg
  /// demonstration). The draws are kept as fractions of the bound, so scaling is exact.
  VisionError scaled(double position_error_radius, double yaw_error) const;
  /// An estimate of the hole frame H from the true block frame K: K * error * noise, turned to H (z into the hole).
  Pose locate(const Pose& X_WK, double position_error_radius, double yaw_error);
  const VisionSettings& settings() const { return settings_; }

 private:
  VisionSettings settings_;
  double unit_x_ = 0, unit_y_ = 0, unit_yaw_ = 0;  // the error as fractions of the bounds
  Rng noise_;
};

}  // namespace armmon::sim
