// SPDX-License-Identifier: Apache-2.0
// The one place where the paper's units (mm, degrees, N, N·mm) meet SI (m, rad, N, N·m).
// Six-vectors are (x y z rx ry rz); wrenches (fx fy fz tx ty tz).
#pragma once

#include <string>

#include "sim/types.h"

namespace armmon::daemon {

/// SI per paper unit, per axis, for offsets and velocities: mm -> m, deg -> rad (per second alike).
Vector6 motion_unit();
/// SI per paper unit, per axis, for wrenches: N -> N, N·mm -> N·m.
Vector6 wrench_unit();

Vector6 from_paper_offset(const Vector6& mm_deg);      ///< mm, deg -> m, rad (also mm/s, deg/s -> m/s, rad/s)
Vector6 to_paper_offset(const Vector6& m_rad);
Vector6 from_paper_wrench(const Vector6& n_nmm);       ///< N, N·mm -> N, N·m
Vector6 to_paper_wrench(const Vector6& n_nm);
/// An accommodation (gain) matrix from (mm/s)/N, (mm/s)/(N·mm), (deg/s)/N, (deg/s)/(N·mm) to SI:
/// A_SI[i][j] = A_paper[i][j] * motion_unit[i] / wrench_unit[j].
Matrix6 from_paper_accommodation(const Matrix6& paper);
Matrix6 to_paper_accommodation(const Matrix6& si);
/// A stiffness per axis from N/m and N·m/rad to N/mm and N·mm/deg: k_paper[i] = k_SI[i] * motion_unit[i] / wrench_unit[i].
Vector6 to_paper_stiffness(const Vector6& si);
/// A six-vector as the Scheme face writes it, `#(a b c d e f)`, %g each (traces' `# command` rows).
std::string format_vector6(const Vector6& v);
/// A position in mm -> m.
inline double from_mm(double mm) { return mm * 1e-3; }
inline double to_mm(double m) { return m * 1e3; }
inline double from_deg(double deg) { return deg * M_PI / 180.0; }
inline double to_deg(double rad) { return rad * 180.0 / M_PI; }
/// A time or period in s -> ms (traces and settings lines).
inline double to_ms(double s) { return s * 1e3; }
inline double from_ms(double ms) { return ms * 1e-3; }
/// A position vector in mm -> m.
inline Eigen::Vector3d from_mm(const Eigen::Vector3d& p_mm) { return p_mm * 1e-3; }
/// An area in m^2 -> mm^2.
inline double to_mm2(double m2) { return m2 * 1e6; }
/// Joint angles in degrees (the Scheme face) -> rad, and back; each joint by the same factor as motion_unit()'s.
inline JointVector joints_from_deg(const Vector6& q_deg) { return q_deg * (M_PI / 180.0); }
inline Vector6 joints_to_deg(const JointVector& q) { return q * (180.0 / M_PI); }
/// Joint torques from N·m to N·mm, the Scheme face's unit of torque.
inline Vector6 joint_torques_to_paper(const JointVector& tau) { return tau * 1e3; }
/// A pose whose translation is in mm (the Scheme face) to SI, and back.
Pose pose_from_mm(const Pose& X_mm);
Pose pose_to_mm(const Pose& X_m);

}  // namespace armmon::daemon
