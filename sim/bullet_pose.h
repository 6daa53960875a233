// SPDX-License-Identifier: Apache-2.0
// Conversions between Eigen's vectors and poses and Bullet's, for the files that build Bullet worlds.
#pragma once

#include <LinearMath/btTransform.h>

#include "sim/types.h"

namespace armmon::sim {

inline btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d from_bt(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btTransform to_bt(const Pose& X) {
  const Eigen::Quaterniond q(X.rotation());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), to_bt(X.translation()));
}

inline Pose from_bt(const btTransform& X) {
  const btQuaternion r = X.getRotation();
  Pose pose(Eigen::Quaterniond(r.w(), r.x(), r.y(), r.z()));
  pose.translation() = from_bt(X.getOrigin());
  return pose;
}

}  // namespace armmon::sim
