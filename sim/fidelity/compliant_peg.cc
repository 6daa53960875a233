// SPDX-License-Identifier: Apache-2.0
#include "sim/fidelity/compliant_peg.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <btBulletDynamicsCommon.h>

#include "sim/collision_geometry.h"
#include "sim/bullet_pose.h"
#include "sim/contact/block_shape.h"
#include "sim/contact/extruded_hole.h"
#include "sim/contact/peg_block_algorithm.h"
#include "sim/contact/peg_hole_contact.h"
#include "sim/contact/solver_settings.h"

extern btScalar gContactBreakingThreshold;

namespace armmon::sim::fidelity {
namespace {

// The cell's value (sim/cell.cc): process-wide, so every world in the process must agree on it (design §4).
constexpr double kContactBreakingThreshold = 1.0e-5;  // m
// Steps a two-point contact must last before it counts (contact points of a sliding peg come and go).
constexpr int kTwoPointHold = 20;
// A contact is lateral (a wall or a rim pressing the peg's side) when its normal is within 60° of horizontal.
constexpr double kLateralNormalZ = 0.5;

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

const char* to_string(RigOutcome outcome) {
  switch (outcome) {
    case RigOutcome::inserted: return "inserted";
    case RigOutcome::stuck: return "stuck";
    case RigOutcome::timeout: return "timeout";
    case RigOutcome::left: return "left";
  }
  return "?";
}

RigResult run_descent(const RigSettings& s, const RigStart& start) {
  if (!(s.margin > 0 && s.margin <= s.clearance / 10))
    throw std::invalid_argument("margin: must be positive and at most a tenth of the clearance");
  if (!(s.physics_step > 0 && s.physics_step <= 0.002)) throw std::invalid_argument("physics-step: must be in (0, 2 ms]");
  static std::once_flag once;
  std::call_once(once, [] { gContactBreakingThreshold = kContactBreakingThreshold; });

  const PegGeometry peg{Section::make(Circle{s.peg_diameter}), s.peg_length, s.peg_tip_chamfer};
  const HoleGeometry hole{Section::make(Circle{s.peg_diameter}), s.clearance, s.hole_depth, s.hole_chamfer, 0.06, 0.05};
  validate(peg);
  validate(hole);
  const double dt = s.physics_step;

  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher(&configuration);
  dispatcher.setDispatcherFlags(0);  // absolute contact-breaking threshold (design §4)
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &configuration);
  world.setGravity(btVector3(0, 0, 0));
  world.getSolverInfo().m_numIterations = 30;
  world.getSolverInfo().m_splitImpulse = s.split_impulse;
  if (s.contact == ContactBackend::exact) contact::configure_solver(world.getSolverInfo(), dt);  // as the cell does

  // The peg: B at its centroid; P at the tip face's centre, +z out of the tip (collision_geometry.h).
  ShapeStore store;
  const Eigen::Vector3d c_P = peg_centroid_P(peg);
  const Pose X_BP(Eigen::Translation3d(-c_P));
  btCompoundShape* peg_shape = build_peg_shape(peg, to_bt(X_BP), s.margin, store);
  const Pose X_KP0 = Eigen::Translation3d(start.lateral, 0, start.height) *
                     Eigen::AngleAxisd(-start.tilt, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  const Eigen::Matrix3d I = peg_inertia_about_centroid(peg, s.peg_mass);
  btRigidBody::btRigidBodyConstructionInfo peg_info(s.peg_mass, nullptr, peg_shape, btVector3(I(0, 0), I(1, 1), I(2, 2)));
  peg_info.m_startWorldTransform = to_bt(X_KP0 * X_BP.inverse());
  // Bullet's pair friction is the product of the bodies' (btManifoldResult::calculateCombinedFriction): the block
  // carries 1, the peg the pair's μ.
  peg_info.m_friction = s.friction;
  peg_info.m_linearDamping = 0;
  peg_info.m_angularDamping = 0;
  btRigidBody peg_body(peg_info);
  peg_body.setActivationState(DISABLE_DEACTIVATION);

  btCollisionShape* block_shape = nullptr;
  std::unique_ptr<contact::PegHoleContact> engine;
  std::unique_ptr<contact::ContactEngineRegistration> registration;
  if (s.contact == ContactBackend::exact) {
    const Section h = hole.peg_section.offset(hole.clearance);
    auto distance = std::make_shared<contact::ExtrudedHole>(contact::Outline::from_section(h), hole.depth, hole.chamfer,
                                                            hole.block_half_width, hole.block_height);
    block_shape = store.make<contact::BlockShape>(distance);
    contact::ContactSettings engine_settings;
    engine_settings.threshold = std::max(s.margin, s.clearance / 4);  // as the cell (sim/cell.cc)
    engine = std::make_unique<contact::PegHoleContact>(distance, peg.section, peg.length, peg.tip_chamfer, engine_settings);
    registration = std::make_unique<contact::ContactEngineRegistration>(dispatcher, &peg_body, to_bt(X_BP), *engine);
  } else {
    block_shape = build_block_shape(hole, s.margin, store);
  }
  btRigidBody::btRigidBodyConstructionInfo block_info(0, nullptr, block_shape);
  block_info.m_friction = 1.0;
  btRigidBody block_body(block_info);
  block_body.setActivationState(DISABLE_DEACTIVATION);
  world.addRigidBody(&peg_body);
  world.addRigidBody(&block_body);

  // The support: the compliance centre C's rest pose, moving down K's z.
  const Pose X_PC(Eigen::Translation3d(0, 0, -s.compliance_centre));
  const Pose X_KS0 = X_KP0 * X_PC;
  const Pose X_BC = X_BP * X_PC;
  // Damping against the mass and the centroidal inertia (the smallest a rotation sees: a larger one, about C,
  // made the explicit damping term unstable at 500 N·m/rad and 0.5 ms).
  const double inertia[6] = {s.peg_mass, s.peg_mass, s.peg_mass, I(0, 0), I(1, 1), I(2, 2)};
  Vector6 damping;
  for (int i = 0; i < 6; ++i) damping[i] = 2 * s.damping_ratio * std::sqrt(s.stiffness[i] * inertia[i]);
  const double stop_depth = s.stop_depth > 0 ? s.stop_depth : s.hole_depth - 0.5e-3;

  RigResult r;
  int two_point_steps = 0;
  RigResult candidate;  // the two-point fields at the first step of the current run of two-point steps
  const auto max_steps = static_cast<std::int64_t>(s.max_time / dt + 0.5);
  double push = 0;
  for (std::int64_t step = 0; step < max_steps; ++step) {
    const double t = static_cast<double>(step) * dt;
    Pose X_KS = X_KS0;
    X_KS.translation().z() -= s.speed * t;
    const Pose X_KB = from_bt(peg_body.getWorldTransform());
    const Pose X_KC = X_KB * X_BC;
    const Eigen::Matrix3d R_KS = X_KS.rotation();
    const Eigen::Vector3d v_B = from_bt(peg_body.getLinearVelocity()), w_B = from_bt(peg_body.getAngularVelocity());
    const Eigen::Vector3d v_C = v_B + w_B.cross(X_KC.translation() - X_KB.translation());
    const Eigen::Vector3d e_S = R_KS.transpose() * (X_KS.translation() - X_KC.translation());
    const Eigen::Vector3d r_S = R_KS.transpose() * rotation_vector(R_KS * X_KC.rotation().transpose());
    const Eigen::Vector3d de_S = R_KS.transpose() * (Eigen::Vector3d(0, 0, -s.speed) - v_C);
    const Eigen::Vector3d dr_S = R_KS.transpose() * (-w_B);
    const Eigen::Vector3d f_S = s.stiffness.head<3>().cwiseProduct(e_S) + damping.head<3>().cwiseProduct(de_S);
    const Eigen::Vector3d m_S = s.stiffness.tail<3>().cwiseProduct(r_S) + damping.tail<3>().cwiseProduct(dr_S);
    const Eigen::Vector3d f_K = R_KS * f_S;
    push = s.stiffness[2] * e_S.z();  // along the axis, into the hole (P's +z); the spring's, without its damping
    if (s.wrench_mode) {
      const Eigen::Vector3d f(s.wrench_fx, 0, -s.wrench_fz);
      // At the axis point level with the tip's chamfer foot (where the wall contact is): docs/fidelity.md.
      const Eigen::Vector3d at_K = X_KB * X_BP * Eigen::Vector3d(0, 0, -s.peg_tip_chamfer);
      peg_body.applyCentralForce(to_bt(f));
      peg_body.applyTorque(to_bt(Eigen::Vector3d(0, s.wrench_m, 0) + (at_K - X_KB.translation()).cross(f)));
      push = s.wrench_fz;
    } else {
      peg_body.applyCentralForce(to_bt(f_K));
      peg_body.applyTorque(to_bt(R_KS * m_S + (X_KC.translation() - X_KB.translation()).cross(f_K)));
    }

    world.stepSimulation(dt, 0, dt);
    ++r.steps;

    const Pose X_KP = from_bt(peg_body.getWorldTransform()) * X_BP;
    const Eigen::Vector3d tip = X_KP.translation();
    const Eigen::Vector3d axis = X_KP.rotation().col(2);  // into the hole
    const double depth = -tip.z();
    const double tilt = std::acos(std::clamp(-axis.z(), -1.0, 1.0));
    r.max_depth = std::max(r.max_depth, depth);
    // Lateral contacts on each side of the axis: the deepest point's distance above the tip along the axis.
    bool plus = false, minus = false;
    double plus_s = 0, minus_s = 0, plus_z = 1, minus_z = 1;
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
      const bool peg_first = manifold->getBody0() == &peg_body;
      if (!peg_first && manifold->getBody1() != &peg_body) continue;
      for (int k = 0; k < manifold->getNumContacts(); ++k) {
        const btManifoldPoint& p = manifold->getContactPoint(k);
        if (p.getDistance() > 0 && p.getAppliedImpulse() <= 0) continue;  // the cell's rule (sim/cell.cc)
        r.deepest_penetration = std::max(r.deepest_penetration, -static_cast<double>(p.getDistance()));
        const Eigen::Vector3d normal = (peg_first ? 1.0 : -1.0) * from_bt(p.m_normalWorldOnB);
        if (std::abs(normal.z()) > kLateralNormalZ) continue;
        const Eigen::Vector3d at = from_bt(peg_first ? p.getPositionWorldOnA() : p.getPositionWorldOnB());
        const double above_tip = -(at - tip).dot(axis);
        if (at.x() > 0 && at.z() < plus_z) {
          plus = true, plus_z = at.z(), plus_s = above_tip;
        } else if (at.x() < 0 && at.z() < minus_z) {
          minus = true, minus_z = at.z(), minus_s = above_tip;
        }
      }
    }
    if (plus && minus) {
      if (two_point_steps == 0) {
        candidate.two_point_depth = depth;
        candidate.two_point_tilt = tilt;
        candidate.two_point_separation = std::abs(plus_s - minus_s);
        candidate.two_point_force = push;
      }
      if (++two_point_steps == kTwoPointHold && !r.two_point) {
        r.two_point = true;
        r.two_point_depth = candidate.two_point_depth;
        r.two_point_tilt = candidate.two_point_tilt;
        r.two_point_separation = candidate.two_point_separation;
        r.two_point_force = candidate.two_point_force;
      }
    } else {
      two_point_steps = 0;
    }
    if (step == 0) r.start_depth = depth;
    r.final_depth = depth;
    r.final_tilt = tilt;
    r.final_force = push;
    r.peak_force = std::max(r.peak_force, push);
    r.time = static_cast<double>(step + 1) * dt;
    if (s.wrench_mode) {
      const double moved = depth - r.start_depth;
      if (moved >= 0.5e-3) {
        r.outcome = RigOutcome::inserted;
        break;
      }
      if (r.time >= s.wrench_time - 0.5 * dt) {
        r.outcome = plus && minus ? RigOutcome::stuck : RigOutcome::left;
        break;
      }
      continue;
    }
    if (depth >= stop_depth ||
        (s.stop_past_two_point > 0 && r.two_point && depth >= r.two_point_depth + s.stop_past_two_point)) {
      r.outcome = RigOutcome::inserted;
      break;
    }
    if (push >= s.max_force) {
      r.outcome = RigOutcome::stuck;
      break;
    }
  }
  world.removeRigidBody(&peg_body);
  world.removeRigidBody(&block_body);
  return r;
}

}  // namespace armmon::sim::fidelity
