// SPDX-License-Identifier: Apache-2.0
#include "sim/mujoco/mujoco_push.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>

#include "sim/bullet_pose.h"
#include "sim/collision_geometry.h"
#include "sim/wrist_spring.h"

namespace armmon::sim::mujoco {
namespace {

// The pieces are built with a nanometre of Bullet margin, so their points are the nominal surfaces (make_hull moves
// a hull's points in by the margin, which Bullet adds back; MuJoCo adds none: its geom margin stays 0).
constexpr double kNominalMargin = 1e-9;  // m

std::string num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

std::string pos_quat(const Pose& X) {
  const Eigen::Quaterniond q(X.rotation());
  const Eigen::Vector3d p = X.translation();
  return "pos=\"" + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\" quat=\"" + num(q.w()) + " " + num(q.x()) +
         " " + num(q.y()) + " " + num(q.z()) + "\"";
}

// The children of a compound as MuJoCo geoms (appended to geoms) and mesh assets (to assets); returns their count.
int emit_child(const btCompoundShape& compound, int i, const std::string& prefix, std::string* assets,
               std::string* geoms) {
  {
    const btCollisionShape* child = compound.getChildShape(i);
    const std::string where = pos_quat(from_bt(compound.getChildTransform(i)));
    const std::string name = prefix + std::to_string(i);
    switch (child->getShapeType()) {
      case BOX_SHAPE_PROXYTYPE: {
        const btVector3 h = static_cast<const btBoxShape*>(child)->getHalfExtentsWithMargin();
        *geoms += "<geom name=\"" + name + "\" type=\"box\" size=\"" + num(h.x()) + " " + num(h.y()) + " " + num(h.z()) +
                  "\" " + where + "/>\n";
        break;
      }
      case CYLINDER_SHAPE_PROXYTYPE: {  // btCylinderShapeZ: its axis along z, as MuJoCo's
        const btVector3 h = static_cast<const btCylinderShape*>(child)->getHalfExtentsWithMargin();
        *geoms += "<geom name=\"" + name + "\" type=\"cylinder\" size=\"" + num(h.x()) + " " + num(h.z()) + "\" " +
                  where + "/>\n";
        break;
      }
      case CONVEX_HULL_SHAPE_PROXYTYPE: {
        const auto* hull = static_cast<const btConvexHullShape*>(child);
        std::string vertices;
        for (int k = 0; k < hull->getNumPoints(); ++k) {
          const btVector3& p = hull->getUnscaledPoints()[k];
          vertices += (k ? " " : "") + num(p.x()) + " " + num(p.y()) + " " + num(p.z());
        }
        *assets += "<mesh name=\"" + name + "\" vertex=\"" + vertices + "\"/>\n";
        *geoms += "<geom name=\"" + name + "\" type=\"mesh\" mesh=\"" + name + "\" " + where + "/>\n";
        break;
      }
      default:
        throw std::runtime_error("mujoco: no MuJoCo geom for Bullet shape type " + std::to_string(child->getShapeType()));
    }
  }
  return 1;
}

int emit_compound(const btCompoundShape& compound, const std::string& prefix, std::string* assets, std::string* geoms) {
  for (int i = 0; i < compound.getNumChildShapes(); ++i) emit_child(compound, i, prefix, assets, geoms);
  return compound.getNumChildShapes();
}

// The corners of a box or the points of a hull child, in the compound's frame.
std::vector<Eigen::Vector3d> child_points(const btCompoundShape& compound, int i) {
  const Pose X = from_bt(compound.getChildTransform(i));
  const btCollisionShape* child = compound.getChildShape(i);
  std::vector<Eigen::Vector3d> points;
  if (child->getShapeType() == BOX_SHAPE_PROXYTYPE) {
    const btVector3 h = static_cast<const btBoxShape*>(child)->getHalfExtentsWithMargin();
    for (int c = 0; c < 8; ++c)
      points.push_back(X * Eigen::Vector3d((c & 1 ? 1 : -1) * h.x(), (c & 2 ? 1 : -1) * h.y(), (c & 4 ? 1 : -1) * h.z()));
  } else if (child->getShapeType() == CONVEX_HULL_SHAPE_PROXYTYPE) {
    const auto* hull = static_cast<const btConvexHullShape*>(child);
    for (int k = 0; k < hull->getNumPoints(); ++k) points.push_back(X * from_bt(hull->getUnscaledPoints()[k]));
  }
  return points;
}

// The block's pieces merged per edge of the hole's outline (MujocoSettings::merge_edge_pieces), as geoms and
// meshes; returns the number of pieces. A piece joins edge i when its centroid lies in the edge's sector (between
// the bisectors at its ends), it touches the hole's surface there, and every point of it lies in the material
// behind the edge: outside the wall's line and the chamfer's plane. Their hull then lies there too, which for a
// convex hole is all block.
int emit_block_merged(const btCompoundShape& compound, const HoleGeometry& hole, std::string* assets,
                      std::string* geoms) {
  const std::vector<Eigen::Vector2d> v = hole_outline_K(hole);
  const std::size_t n = v.size();
  const double tolerance = 1e-8;  // m: the hulls' points lie kNominalMargin inside their nominal faces
  std::vector<std::vector<Eigen::Vector3d>> groups(n);
  std::vector<int> alone;
  for (int c = 0; c < compound.getNumChildShapes(); ++c) {
    const std::vector<Eigen::Vector3d> points = child_points(compound, c);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : points) centroid += p / static_cast<double>(points.size());
    int edge = -1;
    for (std::size_t i = 0; i < n && edge < 0 && !points.empty(); ++i) {
      const Eigen::Vector2d a = v[i], b = v[(i + 1) % n];
      const Eigen::Vector2d t = (b - a).normalized(), normal(t.y(), -t.x());
      const Eigen::Vector2d t_prev = (a - v[(i + n - 1) % n]).normalized(), t_next = (v[(i + 2) % n] - b).normalized();
      const Eigen::Vector2d start = (t_prev + t).normalized(), end = (t + t_next).normalized();
      const Eigen::Vector2d c2 = centroid.head<2>();
      // In the sector: past the bisector at a (its plane's normal the mean of the two edges' directions), not past
      // the one at b.
      if (start.dot(c2 - a) < 0 || end.dot(c2 - b) > 0) continue;
      const double h = normal.dot(a);
      bool behind = true;
      double closest = 1;  // m: how far the piece is from the edge's wall and chamfer
      for (const auto& p : points) {
        const double out = normal.dot(p.head<2>());
        const double surface = std::max(h, h + hole.chamfer + p.z());
        behind = behind && out >= surface - tolerance;
        closest = std::min(closest, out - surface);
      }
      // Only the pieces on the hole's surface (the wall box, the box beside the chamfer, the wedge); the outer frame
      // stays as it is.
      if (behind && closest <= tolerance) edge = static_cast<int>(i);
    }
    if (edge < 0) {
      alone.push_back(c);
    } else {
      auto& group = groups[static_cast<std::size_t>(edge)];
      group.insert(group.end(), points.begin(), points.end());
    }
  }
  int pieces = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (groups[i].empty()) continue;
    const std::string name = "edge" + std::to_string(i);
    std::string vertices;
    for (const auto& p : groups[i]) vertices += (vertices.empty() ? "" : " ") + num(p.x()) + " " + num(p.y()) + " " + num(p.z());
    *assets += "<mesh name=\"" + name + "\" vertex=\"" + vertices + "\"/>\n";
    *geoms += "<geom name=\"" + name + "\" type=\"mesh\" mesh=\"" + name + "\"/>\n";
    ++pieces;
  }
  for (int c : alone) pieces += emit_child(compound, c, "block", assets, geoms);
  return pieces;
}

}  // namespace

MujocoPush::MujocoPush(const PushReplay& replay, const MujocoSettings& settings) : bodies_(replay), settings_(settings) {
  bodies_.flange.clear();
  bodies_.flange.shrink_to_fit();
  const double dt = replay.physics_step;

  ShapeStore store;
  const btCompoundShape* block = build_block_shape(replay.hole, kNominalMargin, store);
  const btCompoundShape* peg = build_peg_shape(replay.peg, to_bt(replay.X_BT), kNominalMargin, store);
  std::string assets, block_geoms, peg_geoms;
  block_pieces_ = settings.merge_edge_pieces ? emit_block_merged(*block, replay.hole, &assets, &block_geoms)
                                             : emit_compound(*block, "block", &assets, &block_geoms);
  peg_pieces_ = emit_compound(*peg, "peg", &assets, &peg_geoms);

  const Eigen::Vector3d& g = replay.gravity_W;
  const Eigen::Vector3d& I = replay.payload_inertia;
  const Eigen::Vector3d& t = replay.table_half_extents;
  const double* si = settings.solimp;
  mjcf_ = "<mujoco model=\"armmon-push\">\n"
          "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
          "<option timestep=\"" + num(dt) + "\" gravity=\"" + num(g.x()) + " " + num(g.y()) + " " + num(g.z()) +
          "\" integrator=\"" + settings.integrator + "\" solver=\"" + settings.solver + "\" iterations=\"" +
          std::to_string(settings.iterations) + "\" tolerance=\"" + num(settings.tolerance) + "\" cone=\"" +
          settings.cone + "\" impratio=\"" + num(settings.impratio) + "\" noslip_iterations=\"" +
          std::to_string(settings.noslip_iterations) + "\"/>\n"
          "<size njmax=\"600\" nconmax=\"200\"/>\n"
          "<default><geom condim=\"3\" margin=\"0\" friction=\"" + num(replay.friction) + " 0 0\" solref=\"" +
          num(settings.solref_steps * dt) + " " + num(settings.solref_damping) + "\" solimp=\"" + num(si[0]) + " " +
          num(si[1]) + " " + num(si[2]) + " " + num(si[3]) + " " + num(si[4]) + "\"/></default>\n"
          "<asset>\n" + assets + "</asset>\n"
          "<worldbody>\n"
          "<geom name=\"table\" type=\"box\" size=\"" + num(t.x()) + " " + num(t.y()) + " " + num(t.z()) + "\" " +
          pos_quat(replay.X_WTable) + "/>\n"
          "<body name=\"block\" " + pos_quat(replay.X_WK) + ">\n" + block_geoms + "</body>\n"
          "<body name=\"payload\" " + pos_quat(replay.X_WB_start) + ">\n<freejoint/>\n"
          "<inertial pos=\"0 0 0\" mass=\"" + num(replay.payload_mass) + "\" diaginertia=\"" + num(I.x()) + " " +
          num(I.y()) + " " + num(I.z()) + "\"/>\n" + peg_geoms + "</body>\n"
          "</worldbody>\n</mujoco>\n";

  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* file = "armmon-push.xml";
  if (mj_makeEmptyFileVFS(&vfs, file, static_cast<int>(mjcf_.size())) != 0)
    throw std::runtime_error("mujoco: cannot make the model's in-memory file");
  const int index = mj_findFileVFS(&vfs, file);
  std::copy(mjcf_.begin(), mjcf_.end(), static_cast<char*>(vfs.filedata[index]));
  char error[1000] = "";
  model_ = mj_loadXML(file, &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (!model_) throw std::runtime_error(std::string("mujoco: the model does not load: ") + error);
  data_ = mj_makeData(model_);
  payload_body_ = mj_name2id(model_, mjOBJ_BODY, "payload");
  // The payload's start: its pose is the body's (qpos0), its twist the recording's. MuJoCo's free joint takes the
  // linear velocity in W and the angular one in the body's axes.
  const Eigen::Vector3d w_B = replay.X_WB_start.rotation().transpose() * replay.payload_twist_start.tail<3>();
  for (int i = 0; i < 3; ++i) {
    data_->qvel[i] = replay.payload_twist_start[i];
    data_->qvel[3 + i] = w_B[i];
  }
  mj_forward(model_, data_);
}

MujocoPush::~MujocoPush() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

Pose MujocoPush::X_WB() const {
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(data_->qpos[0], data_->qpos[1], data_->qpos[2]);
  X.linear() = Eigen::Quaterniond(data_->qpos[3], data_->qpos[4], data_->qpos[5], data_->qpos[6]).normalized().toRotationMatrix();
  return X;
}

Pose MujocoPush::X_HT() const { return bodies_.X_WH.inverse() * X_WB() * bodies_.X_BT; }

void MujocoPush::step(const FlangeSample& flange) {
  const Pose X_WB_now = X_WB();
  WristSpringState state;
  state.X_WE_flange = flange.X_WF * bodies_.X_FE;
  state.X_WE_peg = X_WB_now * bodies_.X_BE;
  state.v_flange_W = flange.twist_W.head<3>();
  state.w_flange_W = flange.twist_W.tail<3>();
  state.p_com_W = X_WB_now.translation();
  state.v_com_W = Eigen::Vector3d(data_->qvel[0], data_->qvel[1], data_->qvel[2]);
  state.w_peg_W = X_WB_now.rotation() * Eigen::Vector3d(data_->qvel[3], data_->qvel[4], data_->qvel[5]);
  const WristSpringWrench spring = wrist_spring(state, bodies_.stiffness, bodies_.damping);
  wrench_E_ = spring.wrench_E;
  mjtNum* applied = data_->xfrc_applied + 6 * payload_body_;  // at the body's centre of mass, in W
  for (int i = 0; i < 3; ++i) {
    applied[i] = spring.force_W[i];
    applied[3 + i] = spring.torque_at_com_W[i];
  }
  mj_step(model_, data_);
  ++steps_;
  solver_iterations_ += data_->solver_iter;
}

namespace {
mjtNum milliseconds_now() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void MujocoPush::set_timers(bool on) { mjcb_time = on ? milliseconds_now : nullptr; }

double MujocoPush::collision_share() const {
  const double step = data_->timer[mjTIMER_STEP].duration;
  return step > 0 ? data_->timer[mjTIMER_POS_COLLISION].duration / step : 0.0;
}

double MujocoPush::solver_share() const {
  const double step = data_->timer[mjTIMER_STEP].duration;
  return step > 0 ? data_->timer[mjTIMER_CONSTRAINT].duration / step : 0.0;
}

int MujocoPush::contact_count() const { return data_->ncon; }

double MujocoPush::deepest_penetration() const {
  double deepest = 0;
  for (int i = 0; i < data_->ncon; ++i) deepest = std::max(deepest, -data_->contact[i].dist);
  return deepest;
}

std::string MujocoPush::describe(const MujocoSettings& settings, double physics_step) {
  const double* si = settings.solimp;
  return std::string("MuJoCo ") + mj_versionString() + ", " + settings.integrator + " integrator, " + settings.solver +
         " solver (at most " + std::to_string(settings.iterations) + " iterations, tolerance " + num(settings.tolerance) +
         "), " + settings.cone + " cone, impratio " + num(settings.impratio) + ", noslip " +
         std::to_string(settings.noslip_iterations) + ", solref " + num(settings.solref_steps * physics_step) +
         " s " + num(settings.solref_damping) + ", solimp " + num(si[0]) + " " + num(si[1]) + " " + num(si[2]) + " m, " +
         "condim 3, margin 0, timestep " + num(physics_step) + " s";
}

}  // namespace armmon::sim::mujoco
