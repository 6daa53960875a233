// SPDX-License-Identifier: Apache-2.0
#include "sim/grasp_coupling.h"

#include <BulletDynamics/ConstraintSolver/btSolverBody.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "sim/bullet_pose.h"

namespace armmon::sim {

GraspCoupling::GraspCoupling(btMultiBody* arm, int link, btRigidBody* payload, const Vector6& stiffness,
                             const Vector6& damping)
    : btMultiBodyConstraint(arm, nullptr, link, -1, 6, false, MULTIBODY_CONSTRAINT_FIXED),
      payload_(payload),
      stiffness_(stiffness),
      damping_(damping) {
  m_data.resize(6);  // the rows' applied impulses
  setMaxAppliedImpulse(SIMD_INFINITY);
}

void GraspCoupling::set_state(const Eigen::Matrix3d& R_WE, const Eigen::Vector3d& p_flange_W,
                              const Eigen::Vector3d& p_payload_W, const Vector6& deflection_E) {
  R_WE_ = R_WE;
  p_flange_W_ = p_flange_W;
  p_payload_W_ = p_payload_W;
  deflection_E_ = deflection_E;
}

int GraspCoupling::getIslandIdA() const {
  const btMultiBodyLinkCollider* collider = m_bodyA->getLink(m_linkA).m_collider;
  return collider ? collider->getIslandTag() : -1;
}

int GraspCoupling::getIslandIdB() const { return payload_->getIslandTag(); }

void GraspCoupling::createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                         const btContactSolverInfo& info) {
  const double h = info.m_timeStep;
  const btVector3 pA = to_bt(p_flange_W_), pB = to_bt(p_payload_W_);
  for (int i = 0; i < 6; ++i) {
    btMultiBodySolverConstraint& row = rows.expandNonInitializing();
    row.m_orgConstraint = this;
    row.m_orgDofIndex = i;
    row.m_relpos1CrossNormal.setValue(0, 0, 0);
    row.m_contactNormal1.setValue(0, 0, 0);
    row.m_relpos2CrossNormal.setValue(0, 0, 0);
    row.m_contactNormal2.setValue(0, 0, 0);
    row.m_angularComponentA.setValue(0, 0, 0);
    row.m_angularComponentB.setValue(0, 0, 0);
    row.m_solverBodyIdA = data.m_fixedBodyId;
    row.m_solverBodyIdB = payload_->getCompanionId();
    const btVector3 axis = to_bt(Eigen::Vector3d(R_WE_.col(i % 3)));
    const btVector3 zero(0, 0, 0);
    const double k = stiffness_[i], c = damping_[i];
    // The rate the row drives A - B towards: implicit Euler's spring term, -k x / (hk + c). Bullet fills the row
    // rigidly (rhs = (that - v) / d, no softness); the softness is added below.
    const double target_rate = -k * deflection_E_[i] / (h * k + c);
    fillMultiBodyConstraint(row, data, nullptr, nullptr, i < 3 ? zero : axis, i < 3 ? axis : zero, pA, pB, 0.0, info,
                            -m_maxAppliedImpulse, m_maxAppliedImpulse, i >= 3, 1.0, false, target_rate);
    if (row.m_jacDiagABInv <= 0) continue;  // no mass along this row (not for a payload on an arm)
    // Bullet's generic row reads the payload's velocity before this step's external forces (its weight), which its
    // solver adds only at the end; the spring must meet the velocity the step will have.
    const btSolverBody& body = data.m_solverBodyPool->at(row.m_solverBodyIdB);
    row.m_rhs -= (row.m_contactNormal2.dot(body.m_externalForceImpulse) +
                  row.m_relpos2CrossNormal.dot(body.m_externalTorqueImpulse)) * row.m_jacDiagABInv;
    const double d = 1.0 / row.m_jacDiagABInv;  // the row's inverse effective mass
    const double softness = 1.0 / (h * (h * k + c));
    const double inverse = 1.0 / (d + softness);
    row.m_rhs *= inverse * d;  // (target - v) / (d + softness)
    row.m_rhsPenetration = 0;
    row.m_jacDiagABInv = inverse;
    row.m_cfm = softness * inverse;
  }
}

}  // namespace armmon::sim
