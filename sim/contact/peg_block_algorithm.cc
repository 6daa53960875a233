// SPDX-License-Identifier: Apache-2.0
#include "sim/contact/peg_block_algorithm.h"

#include <new>

#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btEmptyCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <LinearMath/btPoolAllocator.h>

#include "sim/contact/block_shape.h"

namespace armmon::sim::contact {
namespace {

Eigen::Isometry3d to_eigen(const btTransform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btMatrix3x3& R = X.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = R[r][c];
  out.translation() << X.getOrigin().x(), X.getOrigin().y(), X.getOrigin().z();
  return out;
}

btVector3 to_bt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

class PegBlockAlgorithm final : public btCollisionAlgorithm {
 public:
  PegBlockAlgorithm(const btCollisionAlgorithmConstructionInfo& info, const btCollisionObjectWrapper* body0,
                    const btCollisionObjectWrapper* body1, const ContactEngineRegistration::CreateFunc& f)
      : btCollisionAlgorithm(info), peg_(f.peg), X_BP_(&f.X_BP), engine_(f.engine), set_(f.set.get()) {
    // One manifold per face touched, made once with the pair (not per step).
    // Their breaking threshold is the engine's own reporting distance (the manifolds are rebuilt every step, never
    // refreshed, so it only keeps Bullet's own checks consistent), not the process-wide default.
    for (btPersistentManifold*& m : manifolds_) {
      m = m_dispatcher->getNewManifold(body0->getCollisionObject(), body1->getCollisionObject());
      m->setContactBreakingThreshold(engine_->settings().threshold);
    }
  }
  ~PegBlockAlgorithm() override {
    for (btPersistentManifold* m : manifolds_)
      if (m) m_dispatcher->releaseManifold(m);
  }

  void processCollision(const btCollisionObjectWrapper* body0, const btCollisionObjectWrapper* body1,
                        const btDispatcherInfo&, btManifoldResult* result) override {
    result->setPersistentManifold(manifolds_[0]);
    const bool peg_first = body0->getCollisionObject() == peg_;
    const btCollisionObjectWrapper* peg = peg_first ? body0 : body1;
    const btCollisionObjectWrapper* block = peg_first ? body1 : body0;
    const Eigen::Isometry3d X_WK = to_eigen(block->getWorldTransform());
    const Eigen::Isometry3d X_KP = X_WK.inverse() * to_eigen(peg->getWorldTransform() * *X_BP_);
    engine_->collide(X_KP, set_);
    const ContactSet& set = *set_;

    // Keep what the solver accumulated on a point that stays (same id, in whichever manifold it was): Bullet's own
    // replaceContactPoint keeps the same fields.
    struct Kept {
      int id;
      int life;
      btScalar impulse, prev_rhs, lateral1, lateral2;
    };
    Kept kept[kMaxManifolds * MANIFOLD_CACHE_SIZE];
    int old = 0;
    for (btPersistentManifold* m : manifolds_) {
      for (int k = 0; k < m->getNumContacts(); ++k) {
        const btManifoldPoint& p = m->getContactPoint(k);
        kept[old++] = {p.m_index1, p.getLifeTime(), p.m_appliedImpulse, p.m_prevRHS, p.m_appliedImpulseLateral1,
                       p.m_appliedImpulseLateral2};
      }
      m->clearManifold();
    }

    // The manifolds' own order of bodies (A = body 0): Bullet's normal points from B to A.
    const btCollisionObject* a = manifolds_[0]->getBody0();
    const btCollisionObject* b = manifolds_[0]->getBody1();
    const bool peg_is_a = a == peg_;
    const btTransform X_AW = a->getWorldTransform().inverse(), X_BW = b->getWorldTransform().inverse();
    const btScalar friction = btManifoldResult::calculateCombinedFriction(a, b);
    const btScalar restitution = btManifoldResult::calculateCombinedRestitution(a, b);
    const btScalar rolling = btManifoldResult::calculateCombinedRollingFriction(a, b);
    const btScalar spinning = btManifoldResult::calculateCombinedSpinningFriction(a, b);
    const Eigen::Matrix3d R_WK = X_WK.linear();
    for (int g = 0; g < set.manifolds; ++g) {
      for (int k = 0; k < set.count[g]; ++k) {
        const ContactPoint& c = set.points[g][k];
        const btVector3 on_peg = to_bt(X_WK * c.on_peg_K), on_block = to_bt(X_WK * c.on_block_K);
        const btVector3 normal_block = to_bt(R_WK * c.normal_K);
        const btVector3& on_a = peg_is_a ? on_peg : on_block;
        const btVector3& on_b = peg_is_a ? on_block : on_peg;
        btManifoldPoint p(X_AW(on_a), X_BW(on_b), peg_is_a ? normal_block : -normal_block, c.distance);
        p.m_positionWorldOnA = on_a;
        p.m_positionWorldOnB = on_b;
        p.m_combinedFriction = friction;
        p.m_combinedRestitution = restitution;
        p.m_combinedRollingFriction = rolling;
        p.m_combinedSpinningFriction = spinning;
        p.m_index0 = p.m_index1 = c.id;
        for (int j = 0; j < old; ++j) {
          if (kept[j].id != c.id) continue;
          p.m_lifeTime = kept[j].life + 1;
          p.m_appliedImpulse = kept[j].impulse;
          p.m_prevRHS = kept[j].prev_rhs;
          p.m_appliedImpulseLateral1 = kept[j].lateral1;
          p.m_appliedImpulseLateral2 = kept[j].lateral2;
          break;
        }
        manifolds_[g]->addManifoldPoint(p);
      }
    }
  }

  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;  // no continuous collision: the step is small against the peg's speed
  }
  void getAllContactManifolds(btManifoldArray& manifolds) override {
    for (btPersistentManifold* m : manifolds_)
      if (m && m->getNumContacts() > 0) manifolds.push_back(m);
  }

 private:
  const btCollisionObject* peg_;
  // Pointers only: Bullet's pool hands out blocks sized for its own algorithms (see CreateCollisionAlgorithm).
  const btTransform* X_BP_;
  PegHoleContact* engine_;
  ContactSet* set_;
  btPersistentManifold* manifolds_[kMaxManifolds] = {};
};

bool is_block(const btCollisionObjectWrapper* w) { return w->getCollisionShape()->getShapeType() == kBlockShapeType; }

}  // namespace

btCollisionAlgorithm* ContactEngineRegistration::CreateFunc::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& info, const btCollisionObjectWrapper* body0,
    const btCollisionObjectWrapper* body1) {
  const bool ours = (body0->getCollisionObject() == peg && is_block(body1)) ||
                    (body1->getCollisionObject() == peg && is_block(body0));
  if (!ours) {
    // Another compound against the block: this engine knows only its peg.
    void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btEmptyAlgorithm));
    return new (memory) btEmptyAlgorithm(info);
  }
  // The dispatcher's pool blocks are sized for Bullet's own algorithms and its allocate() does not check a larger
  // request (asserts only in debug builds): past that size, the heap (freeCollisionAlgorithm frees either).
  auto* dispatcher = static_cast<btCollisionDispatcher*>(info.m_dispatcher1);
  btPoolAllocator* pool = dispatcher->getCollisionConfiguration()->getCollisionAlgorithmPool();
  void* memory = static_cast<int>(sizeof(PegBlockAlgorithm)) <= pool->getElementSize()
                     ? dispatcher->allocateCollisionAlgorithm(sizeof(PegBlockAlgorithm))
                     : btAlignedAlloc(sizeof(PegBlockAlgorithm), 16);
  return new (memory) PegBlockAlgorithm(info, body0, body1, *this);
}

ContactEngineRegistration::ContactEngineRegistration(btCollisionDispatcher& dispatcher, const btCollisionObject* peg,
                                                     const btTransform& X_BP, PegHoleContact& engine)
    : dispatcher_(dispatcher) {
  auto set = std::make_shared<ContactSet>();  // one result buffer for the pair, whichever order it comes in
  for (CreateFunc* f : {&create_, &create_swapped_}) {
    f->set = set;
    f->peg = peg;
    f->X_BP = X_BP;
    f->engine = &engine;
  }
  create_swapped_.m_swapped = true;
  dispatcher_.registerCollisionCreateFunc(COMPOUND_SHAPE_PROXYTYPE, kBlockShapeType, &create_);
  dispatcher_.registerCollisionCreateFunc(kBlockShapeType, COMPOUND_SHAPE_PROXYTYPE, &create_swapped_);
}

ContactEngineRegistration::~ContactEngineRegistration() = default;

void ContactEngineRegistration::set_peg_frame(const btTransform& X_BP) {
  create_.X_BP = X_BP;
  create_swapped_.X_BP = X_BP;
}

}  // namespace armmon::sim::contact
