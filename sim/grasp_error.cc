// SPDX-License-Identifier: Apache-2.0
#include "sim/grasp_error.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace armmon::sim {
namespace {

bool read_number(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(text.c_str(), &end);
  return errno == 0 && *end == '\0' && std::isfinite(*value);
}

}  // namespace

GraspErrorBound parse_grasp_error(const std::string& text) {
  const std::size_t comma = text.find(',');
  double deg = 0, mm = 0;
  if (comma == std::string::npos || !read_number(text.substr(0, comma), &deg) ||
      !read_number(text.substr(comma + 1), &mm)) {
    throw std::invalid_argument("expected DEG,MM (the tilt's and the offset's bounds, e.g. 2,1), got '" + text + "'");
  }
  if (deg < 0 || deg > kGraspTiltLimit) {
    throw std::invalid_argument("the tilt " + text.substr(0, comma) + " deg is out of range [0, 10 deg]");
  }
  if (mm < 0 || mm > kGraspOffsetLimit) {
    throw std::invalid_argument("the offset " + text.substr(comma + 1) + " mm is out of range [0, 5 mm]");
  }
  return GraspErrorBound{deg * M_PI / 180.0, mm * 1e-3};
}

Grasp draw_grasp(const GraspErrorBound& bound, Rng stream) {
  Grasp g;
  if (!bound.any()) return g;
  const double tilt = stream.uniform01(), axis = stream.uniform01();
  const double offset = stream.uniform01(), direction = stream.uniform01();
  g.tilt = bound.tilt * tilt;
  g.tilt_axis = 2 * M_PI * axis;
  g.offset_F = bound.offset * offset * Eigen::Vector2d(std::cos(2 * M_PI * direction), std::sin(2 * M_PI * direction));
  return g;
}

Pose grasped_tool_frame(double gripper_length, double peg_length, const Grasp& g) {
  const Eigen::Vector3d axis(std::cos(g.tilt_axis), std::sin(g.tilt_axis), 0);
  return Pose(Eigen::Translation3d(g.offset_F.x(), g.offset_F.y(), gripper_length)) * Eigen::AngleAxisd(g.tilt, axis) *
         Eigen::Translation3d(0, 0, peg_length);
}

}  // namespace armmon::sim
