// SPDX-License-Identifier: Apache-2.0
#include "daemon/view/view_scene.h"

#include <cmath>
#include <cstdio>

#include "sim/cell.h"
#include "sim/collision_geometry.h"
#include "sim/puma_kinematics.h"
#include "sim/target_point.h"

namespace armmon::daemon::view {

void put_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", std::abs(v) < 1e-12 ? 0.0 : v);
  out += text;
}

void put_numbers(std::string& out, const double* v, std::size_t n) {
  out += '[';
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out += ',';
    put_number(out, v[i]);
  }
  out += ']';
}

void put_string(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char e[8];
      std::snprintf(e, sizeof e, "\\u%04x", c);
      out += e;
    } else {
      out += c;
    }
  }
  out += '"';
}

namespace {

void put_key(std::string& out, const char* key) {
  out += ",\"";
  out += key;
  out += "\":";
}

// Rows 0..2 of the 4x4, translation in mm.
void put_pose_mm(std::string& out, const Pose& X) {
  double v[12];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) v[r * 4 + c] = X(r, c);
    v[r * 4 + 3] = X(r, 3) * 1e3;
  }
  put_numbers(out, v, 12);
}

void put_outline_mm(std::string& out, const std::vector<Eigen::Vector2d>& points) {
  out += '[';
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i) out += ',';
    const double p[2] = {points[i].x() * 1e3, points[i].y() * 1e3};
    put_numbers(out, p, 2);
  }
  out += ']';
}

}  // namespace

void set_outlines(SceneGeometry& g, const sim::Section& peg) {
  g.peg_outline = peg.outline(64);
  sim::HoleGeometry hole{peg, g.clearance, g.hole_depth, g.hole_chamfer, g.block_half_width, g.block_height};
  g.hole_outline = sim::hole_outline_K(hole);
  try {
    g.target_point = sim::target_point(peg).point;
  } catch (const sim::ShapeError&) {
    g.target_point = Eigen::Vector2d::Zero();  // a near-round polygon has none: the view marks the centre
  }
}

SceneGeometry geometry_of(const sim::Cell& cell, const std::string& timing, bool truth) {
  SceneGeometry g;
  const sim::CellSettings& nominal = cell.settings();
  const sim::CellSettings& shown = truth ? cell.actual_settings() : nominal;
  g.timing = timing;
  g.configuration = nominal.arm_configuration;
  g.truth = truth;
  g.X_W0 = nominal.arm.X_W0;
  g.X_FT = cell.X_FT();
  g.gripper_length = nominal.gripper_length;
  g.peg_length = nominal.peg_length;
  g.peg_tip_chamfer = nominal.peg_tip_chamfer;
  g.clearance = nominal.clearance;
  g.hole_depth = nominal.hole_depth;
  g.hole_chamfer = shown.hole_chamfer;
  g.block_half_width = nominal.block_half_width;
  g.block_height = nominal.block_height;
  g.X_WK = Pose(Eigen::Translation3d(shown.hole_top_W)) * Eigen::AngleAxisd(shown.hole_yaw, Eigen::Vector3d::UnitZ());
  g.nominal_top_z = nominal.hole_top_W.z();
  set_outlines(g, cell.peg_section());
  // The estimate without its per-call noise: the block's true frame moved by the trial's persistent error
  // (sim/vision_system.h), turned to H. What locate-hole answers, to a fifth of a millimetre.
  const sim::VisionError e = cell.vision().error();
  const Pose X_WK_true = cell.X_WH() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  g.X_WH_estimate = X_WK_true * Eigen::Translation3d(e.x, e.y, 0) * Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  return g;
}

std::string scene_json(const SceneGeometry& g) {
  std::string out = "{\"type\":\"scene\"";
  put_key(out, "mode");
  put_string(out, g.mode);
  put_key(out, "title");
  put_string(out, g.title);
  put_key(out, "timing");
  put_string(out, g.timing);
  put_key(out, "configuration");
  put_string(out, g.configuration);
  put_key(out, "truth");
  out += g.truth ? "true" : "false";
  put_key(out, "dh");  // d and a in mm, alpha in rad, per joint
  out += '[';
  const auto& dh = sim::puma560_dh();
  for (std::size_t i = 0; i < dh.size(); ++i) {
    if (i) out += ',';
    const double row[3] = {dh[i].d * 1e3, dh[i].a * 1e3, dh[i].alpha};
    put_numbers(out, row, 3);
  }
  out += ']';
  put_key(out, "X_W0");
  put_pose_mm(out, g.X_W0);
  put_key(out, "X_FT");
  put_pose_mm(out, g.X_FT);
  put_key(out, "gripper_length");
  put_number(out, g.gripper_length * 1e3);
  put_key(out, "peg_length");
  put_number(out, g.peg_length * 1e3);
  put_key(out, "peg_tip_chamfer");
  put_number(out, g.peg_tip_chamfer * 1e3);
  put_key(out, "peg_outline");
  put_outline_mm(out, g.peg_outline);
  put_key(out, "target_point");
  const double tp[2] = {g.target_point.x() * 1e3, g.target_point.y() * 1e3};
  put_numbers(out, tp, 2);
  put_key(out, "hole_outline");
  put_outline_mm(out, g.hole_outline);
  put_key(out, "clearance");
  put_number(out, g.clearance * 1e3);
  put_key(out, "hole_depth");
  put_number(out, g.hole_depth * 1e3);
  put_key(out, "hole_chamfer");
  put_number(out, g.hole_chamfer * 1e3);
  put_key(out, "block_half_width");
  put_number(out, g.block_half_width * 1e3);
  put_key(out, "block_height");
  put_number(out, g.block_height * 1e3);
  put_key(out, "X_WK");
  put_pose_mm(out, g.X_WK);
  put_key(out, "X_WH_estimate");
  if (g.X_WH_estimate) {
    put_pose_mm(out, *g.X_WH_estimate);
  } else {
    out += "null";
  }
  put_key(out, "nominal_top_z");
  put_number(out, g.nominal_top_z * 1e3);
  out += '}';
  return out;
}

}  // namespace armmon::daemon::view
