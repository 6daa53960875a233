// SPDX-License-Identifier: Apache-2.0
// The contact engine inside Bullet: a collision algorithm for the peg (its btCompoundShape, kept for anything
// else it may touch) against the BlockShape, registered with one dispatcher, so every other pair and every other
// world keeps Bullet's own algorithms. Its manifold is rebuilt each step from PegHoleContact's reduced points;
// a point keeps its accumulated impulses (Bullet's warm start) while its persistent id stays in the manifold.
#pragma once

#include <memory>

#include <btBulletCollisionCommon.h>

#include "sim/contact/peg_hole_contact.h"

namespace armmon::sim::contact {

/// Registers the engine for the peg's collision object against BlockShape in `dispatcher` (both orders) and owns
/// the create functions; keep it alive as long as the dispatcher. X_BP: the peg's frame P in its body frame B.
/// The engine is used from the dispatcher's thread only.
class ContactEngineRegistration {
 public:
  ContactEngineRegistration(btCollisionDispatcher& dispatcher, const btCollisionObject* peg, const btTransform& X_BP,
                            PegHoleContact& engine);
  ~ContactEngineRegistration();
  ContactEngineRegistration(const ContactEngineRegistration&) = delete;
  ContactEngineRegistration& operator=(const ContactEngineRegistration&) = delete;
  /// The peg's tip frame in its body's frame from now on (the cell's gripper moves the body's frame to the peg's
  /// own centre of mass while open); the pair's algorithms read it every step.
  void set_peg_frame(const btTransform& X_BP);

  struct CreateFunc : btCollisionAlgorithmCreateFunc {
    const btCollisionObject* peg = nullptr;
    btTransform X_BP;
    PegHoleContact* engine = nullptr;
    std::shared_ptr<ContactSet> set;  // the engine's output, reused every step
    btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& info,
                                                   const btCollisionObjectWrapper* body0,
                                                   const btCollisionObjectWrapper* body1) override;
  };

 private:
  btCollisionDispatcher& dispatcher_;
  CreateFunc create_, create_swapped_;
};

}  // namespace armmon::sim::contact
