// SPDX-License-Identifier: Apache-2.0
#include "sim/vision_system.h"

#include <cmath>
#include <stdexcept>

namespace armmon::sim {

const char* to_string(VisionErrorModel model) { return model == VisionErrorModel::gaussian ? "gaussian" : "uniform"; }

bool parse_vision_error_model(const std::string& name, VisionErrorModel* model) {
  if (name == "uniform") {
    *model = VisionErrorModel::uniform;
  } else if (name == "gaussian") {
    *model = VisionErrorModel::gaussian;
  } else {
    return false;
  }
  return true;
}

VisionSystem::VisionSystem(const VisionSettings& settings, Rng persistent, Rng noise)
    : settings_(settings), noise_(noise) {
  if (!(settings.position_error_radius >= 0 && settings.yaw_error >= 0 && settings.position_noise_stddev >= 0 &&
        settings.yaw_noise_stddev >= 0)) {
    throw std::invalid_argument("vision-error: bounds and noise must not be negative");
  }
  // Always four draws, in this order, so switching the model does not shift anything after them.
  const double a = persistent.uniform01(), b = persistent.uniform(-M_PI, M_PI), c = persistent.uniform(-1.0, 1.0);
  const double g1 = persistent.normal(), g2 = persistent.normal(), g3 = persistent.normal();
  if (settings.model == VisionErrorModel::uniform) {
    const double radius = std::sqrt(a);  // uniform in the unit disc
    unit_x_ = radius * std::cos(b);
    unit_y_ = radius * std::sin(b);
    unit_yaw_ = c;
  } else {
    unit_x_ = g1 / 3;
    unit_y_ = g2 / 3;
    unit_yaw_ = g3 / 3;
  }
}

VisionError VisionSystem::scaled(double position_error_radius, double yaw_error) const {
  return {unit_x_ * position_error_radius, unit_y_ * position_error_radius, unit_yaw_ * yaw_error};
}

Pose VisionSystem::locate(const Pose& X_WK, double position_error_radius, double yaw_error) {
  const VisionError e = scaled(position_error_radius, yaw_error);
  // Three normal draws per call (x, y, yaw), whatever the noise's size.
  const double nx = noise_.normal(), ny = noise_.normal(), nyaw = noise_.normal();
  const double x = e.x + settings_.position_noise_stddev * nx, y = e.y + settings_.position_noise_stddev * ny;
  const double yaw = e.yaw + settings_.yaw_noise_stddev * nyaw;
  const Pose X_KK_estimate = Pose(Eigen::Translation3d(x, y, 0)) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  return X_WK * X_KK_estimate * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
}

}  // namespace armmon::sim
