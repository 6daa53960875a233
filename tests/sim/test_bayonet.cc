// SPDX-License-Identifier: Apache-2.0
// The bayonet's geometry (sim/bayonet.h, sim/contact/bayonet_hole.h, peg_pins.h): its exact distances, its edges, and
// the peg with pins in the hole with L-slots in a bare Bullet world (no arm, no spring, no controller) through the
// contact engine: pins resting on the top face, sliding down the entry, the turn stopped by the slot's end, a pull
// after the turn held by the slot's ceiling. Bad input: one line each.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <memory>

#include <btBulletDynamicsCommon.h>

#include "sim/bayonet.h"
#include "sim/rng.h"
#include "sim/collision_geometry.h"
#include "sim/contact/bayonet_hole.h"
#include "sim/contact/block_shape.h"
#include "sim/contact/peg_block_algorithm.h"
#include "sim/contact/peg_hole_contact.h"
#include "sim/contact/peg_pins.h"
#include "sim/contact/solver_settings.h"

using namespace armmon::sim;
using contact::Vec3;

namespace {

constexpr double mm = 1e-3, deg = M_PI / 180;

// The cell's round peg and hole with the default bayonet.
const Section& peg_section() {
  static const Section s = Section::make(Circle{0.025});
  return s;
}
BayonetGeometry default_bayonet(const BayonetSpec& spec = {}) {
  return bayonet_geometry(spec, BayonetFit{&peg_section(), 0.080, 0.0015, 0.25e-3, 0.025, 0.002});
}
std::shared_ptr<contact::BayonetHole> default_hole(const BayonetGeometry& g) {
  return std::make_shared<contact::BayonetHole>(12.75 * mm, 0.025, 0.002, 0.06, 0.05, g.slots);
}

}  // namespace

TEST_CASE("bayonet: the hole's distance is exact in the material round the slots", "[quick][contact]") {
  const BayonetGeometry g = default_bayonet();
  const auto hole = default_hole(g);
  const double Ro = g.slots.outer_radius, floor = -g.slots.foot_depth, ceiling = floor + g.slots.width;
  REQUIRE(Ro == Approx(16.5 * mm + 2 * 0.25 * mm + 1.5 * mm * 1.5 * mm / (2 * 16.5 * mm)));
  REQUIRE(g.slots.turn == Approx(-30 * deg));  // clockwise seen from above
  Vec3 n;
  // Beyond the entry's outer wall (slot 0 on K's +x): 1 mm into the material, the normal back towards the axis.
  CHECK(hole->distance(Vec3(Ro + 1 * mm, 0, -5 * mm), &n) == Approx(-1 * mm).margin(1e-12));
  CHECK(n.isApprox(Vec3(-1, 0, 0), 1e-12));
  // In the entry: free space (the nearest material is the entry's side, 1.75 mm away from its middle... or the
  // bore's wall, farther); the lower bound is exact here, the entry being the only piece.
  CHECK(hole->distance(Vec3(15 * mm, 0, -5 * mm), &n) == Approx(1.75 * mm).margin(1e-12));
  // Above the turn's ceiling, half-way round the turn (-15° in K): 0.5 mm into the material, pushed down.
  const Vec3 over(16 * mm * std::cos(-15 * deg), 16 * mm * std::sin(-15 * deg), ceiling + 0.5 * mm);
  CHECK(hole->distance(over, &n) == Approx(-0.5 * mm).margin(1e-12));
  CHECK(n.isApprox(Vec3(0, 0, -1), 1e-12));
  // Past the torque stop (-40° in K, mid-height): the end box's far side, offset 1.75 mm from its axis line at -30°.
  const double a = -40 * deg, r = 16 * mm;
  const Vec3 past(r * std::cos(a), r * std::sin(a), 0.5 * (floor + ceiling));
  const double expected = -(r * std::sin(10 * deg) - 1.75 * mm);
  CHECK(hole->distance(past, &n) == Approx(expected).margin(1e-12));
  // Its normal points back into the slot: along the turn's direction reversed (towards the entry, anticlockwise).
  CHECK(n.dot(Vec3(-std::sin(-30 * deg), std::cos(-30 * deg), 0)) == Approx(1).margin(1e-12));
  // Between two slots (60° on) the bore is all there is: its own exact distance.
  CHECK(hole->distance(Vec3(14 * mm * std::cos(60 * deg), 14 * mm * std::sin(60 * deg), -10 * mm), nullptr) ==
        Approx(-(14 - 12.75) * mm).margin(1e-12));
  // Brute force: 1-Lipschitz along random segments (a max of distances), and below the bore where no slot is.
  armmon::sim::Rng rng(5);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(rng.uniform(-20, 20) * mm, rng.uniform(-20, 20) * mm, rng.uniform(-20, 2) * mm);
    const Vec3 q = p + Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * mm;
    CHECK(std::abs(hole->distance(p, nullptr) - hole->distance(q, nullptr)) <= (p - q).norm() + 1e-12);
  }
}

TEST_CASE("bayonet: the hole's convex edges lie on the material's surface and follow the slots' rims",
          "[quick][contact]") {
  const BayonetGeometry g = default_bayonet();
  const auto hole = default_hole(g);
  const double h = 0.5 * g.slots.width, R = 12.75 * mm;
  int points = 0;
  bool mouth_corner = false, stop_line = false, ceiling_edge = false;
  for (const contact::EdgeChain& chain : hole->convex_edges(1 * mm, 10 * mm)) {
    for (const Vec3& p : chain.points_K) {
      ++points;
      REQUIRE(std::abs(hole->distance(p, nullptr)) < 1e-9);
      // The slot's mouth meets the chamfer's top outline at (sqrt((R + c)^2 - h^2), +-h, 0) (slot 0, on +x).
      if ((p - Vec3(std::sqrt(14.75 * mm * 14.75 * mm - h * h), h, 0)).norm() < 1e-9) mouth_corner = true;
      // The torque stop's edge on the bore, at -30° - asin(h / R), from the floor to the ceiling.
      const double a = -30 * deg - std::asin(h / R);
      if (std::abs(p.x() - R * std::cos(a)) < 1e-9 && std::abs(p.y() - R * std::sin(a)) < 1e-9 && p.z() < -11 * mm)
        stop_line = true;
      // The turn's ceiling on the bore.
      if (std::abs(p.z() - (-14 + 3.5) * mm) < 1e-12 && std::abs(p.head<2>().norm() - R) < 1e-9) ceiling_edge = true;
    }
  }
  CHECK(points > 100);
  CHECK(mouth_corner);
  CHECK(stop_line);
  CHECK(ceiling_edge);
}

TEST_CASE("bayonet: the peg's pins have an exact distance and are sampled", "[quick][contact]") {
  const BayonetGeometry g = default_bayonet();
  const contact::PegDistance peg(peg_section(), 0.080, 0.0015, g.pins);
  Vec3 n;
  // Beyond pin 0's end face (P's +x, 10 mm above the tip): 0.5 mm out.
  CHECK(peg.distance(Vec3(16.5 * mm + 0.5 * mm, 0, -10 * mm), &n) == Approx(0.5 * mm).margin(1e-12));
  CHECK(n.isApprox(Vec3(1, 0, 0), 1e-12));
  // Under pin 1 (at 120°), 0.3 mm below its side: the pin's, not the peg's.
  const Vec3 u(std::cos(120 * deg), std::sin(120 * deg), 0);
  CHECK(peg.distance(15 * mm * u + Vec3(0, 0, -10 * mm - 1.8 * mm), &n) == Approx(0.3 * mm).margin(1e-12));
  CHECK(n.isApprox(Vec3(0, 0, -1), 1e-12));
  // Inside a pin, 0.5 mm under its top.
  CHECK(peg.distance(15 * mm * u + Vec3(0, 0, -10 * mm + 1.0 * mm), nullptr) == Approx(-0.5 * mm).margin(1e-12));
  // Away from the pins the plain peg's distance.
  const contact::PegDistance plain(peg_section(), 0.080, 0.0015);
  CHECK(peg.distance(Vec3(14 * mm, 0, -30 * mm), nullptr) == plain.distance(Vec3(14 * mm, 0, -30 * mm), nullptr));
  // Samples: every one on the pin's surface (or the peg's), and more than the plain peg's.
  const contact::PegSamples with = contact::sample_peg(peg_section(), 0.080, 0.0015, 1 * mm, 10 * mm, g.pins);
  const contact::PegSamples without = contact::sample_peg(peg_section(), 0.080, 0.0015, 1 * mm, 10 * mm);
  CHECK(with.points_P.size() > without.points_P.size() + 3 * 40);
  for (std::size_t i = without.points_P.size(); i < with.points_P.size(); ++i)
    REQUIRE(std::abs(contact::pins_distance(g.pins, with.points_P[i], nullptr)) < 1e-12);
}

TEST_CASE("bayonet: bad input gets one clear line", "[quick][contact]") {
  auto message = [](const BayonetSpec& s) -> std::string {
    try {
      default_bayonet(s);
    } catch (const ShapeError& e) {
      return e.what();
    }
    return "";
  };
  BayonetSpec s;
  s.pins = 0;
  CHECK(message(s) == "bayonet: no pins (a bayonet needs 1 to 6)");
  s = {};
  s.slot_width = 2.5 * mm;
  CHECK(message(s) == "bayonet: the slot (2.5 mm wide) is narrower than its pin (3 mm)");
  s = {};
  s.slot_width = 3 * mm;
  CHECK(message(s) == "bayonet: the slot is as wide as its pin (3 mm): no clearance");
  s = {};
  s.pin_height = 70 * mm;
  CHECK(message(s) == "bayonet: pins at 70 mm above the tip reach into the gripper's jaws (they hold the top 20 mm of "
                      "the 80 mm peg)");
  s = {};
  s.pin_height = 2 * mm;
  CHECK(message(s) == "bayonet: pins at 2 mm above the tip stand on its chamfer (at least 3 mm)");
  s = {};
  s.pin_length = 1 * mm;
  CHECK(message(s) == "bayonet: pins 1 mm long do not reach past the hole's chamfer (longer than 2.25 mm)");
  s = {};
  s.turn = 120 * deg;
  CHECK(message(s) == "bayonet: turn 120 deg out of range (0, 90 deg]");
  s = {};
  s.pins = 6;
  s.turn = 60 * deg;
  CHECK(message(s).rfind("bayonet: 6 slots with a 60 deg turn run into each other round the hole", 0) == 0);
  s = {};
  s.foot_depth = 20 * mm;
  CHECK(message(s).rfind("bayonet: with the pins on the foot the tip would stand 28.5 mm deep", 0) == 0);
  s = {};
  s.pin_diameter = 13 * mm;
  s.slot_width = 14 * mm;
  CHECK(message(s) == "bayonet: a 13 mm pin is too thick for a 25 mm peg (below its radius)");
  const Section square = Section::make(RegularPolygon{4, 0.03});
  try {
    bayonet_geometry({}, BayonetFit{&square, 0.080, 0.0015, 0.25e-3, 0.025, 0.002});
    FAIL("a square bayonet was accepted");
  } catch (const ShapeError& e) {
    CHECK(std::string(e.what()) == "bayonet: the peg must be round (--peg round or (circle D))");
  }
  // The text form: unknown keys and non-numbers.
  CHECK_THROWS_WITH(parse_bayonet("pins=3,colour=red"),
                    "bayonet: unknown key 'colour' (pins, pin, length, height, slot, foot, turn)");
  CHECK_THROWS_WITH(parse_bayonet("pin=thick"), "bayonet: pin: expected a number, got 'thick'");
  const BayonetSpec parsed = parse_bayonet("pins=2,pin=2.5,slot=3,turn=45");
  CHECK(parsed.pins == 2);
  CHECK(parsed.pin_diameter == Approx(2.5 * mm));
  CHECK(parsed.turn == Approx(45 * deg));
  CHECK(parse_bayonet(describe_bayonet(parsed)).slot_width == Approx(3 * mm));
}

namespace {

// The peg with pins in the block with L-slots, in a bare world. The peg is driven by forces (a press along its
// axis, a torque about it), with viscous damping standing in for the arm's compliance: the contacts alone decide
// where it stops.
struct Bare {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  ShapeStore store;
  std::unique_ptr<btRigidBody> peg, block;
  std::unique_ptr<contact::PegHoleContact> engine;
  std::unique_ptr<contact::ContactEngineRegistration> registration;
  btTransform X_BP;
  // The cell's payload (gripper and peg on the wrist's spring: 1.5 kg, its inertia), so the damping below is
  // stable at the step.
  const double dt = 1e-3, mass = 1.5;

  // The peg upright over the hole (P's z along K's -z), turned `twist` about its own axis, its tip `depth` down.
  Bare(double twist, double depth) {
    const BayonetGeometry g = default_bayonet();
    const PegGeometry geometry{peg_section(), 0.080, 0.0015};
    dispatcher.setDispatcherFlags(0);
    world.setGravity(btVector3(0, 0, -9.81));
    world.getSolverInfo().m_numIterations = 30;
    world.getSolverInfo().m_splitImpulse = true;
    contact::configure_solver(world.getSolverInfo(), dt);
    const Eigen::Vector3d c_P = peg_centroid_P(geometry);
    X_BP = btTransform(btQuaternion::getIdentity(), btVector3(-c_P.x(), -c_P.y(), -c_P.z()));
    btCompoundShape* peg_shape = build_peg_shape(geometry, X_BP, 1e-5, store);
    const btTransform X_KP(btQuaternion(btVector3(1, 0, 0), M_PI) * btQuaternion(btVector3(0, 0, 1), twist),
                           btVector3(0, 0, -depth));
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, peg_shape, btVector3(4.0e-3, 4.0e-3, 1.5e-3));
    info.m_startWorldTransform = X_KP * X_BP.inverse();
    info.m_friction = 0.3;
    peg = std::make_unique<btRigidBody>(info);
    peg->setActivationState(DISABLE_DEACTIVATION);
    auto hole = default_hole(g);
    btCollisionShape* block_shape = store.make<contact::BlockShape>(hole);
    contact::ContactSettings settings;
    settings.threshold = 0.25e-3 / 4;  // as the cell: a quarter of the clearance
    engine = std::make_unique<contact::PegHoleContact>(hole, peg_section(), 0.080, 0.0015, g.pins, settings);
    registration = std::make_unique<contact::ContactEngineRegistration>(dispatcher, peg.get(), X_BP, *engine);
    btRigidBody::btRigidBodyConstructionInfo block_info(0, nullptr, block_shape);
    block_info.m_friction = 1.0;
    block = std::make_unique<btRigidBody>(block_info);
    world.addRigidBody(peg.get());
    world.addRigidBody(block.get());
  }
  ~Bare() {
    world.removeRigidBody(peg.get());
    world.removeRigidBody(block.get());
  }
  btTransform X_KP() const { return peg->getWorldTransform() * X_BP; }
  double depth() const { return -X_KP().getOrigin().z(); }
  // The turn about the peg's own axis (positive: the locking direction, clockwise seen from above).
  double twist() const {
    const btVector3 x = X_KP().getBasis().getColumn(0);
    return -std::atan2(x.y(), x.x());
  }
  // `press` (N) down the peg's axis (negative: a pull), `torque` (N m) about it (positive: locking), for `seconds`;
  // returns the contacts' mean torque on the peg about its axis (N m, positive: the locking way) and force along K's z over the last
  // tenth of the time.
  struct Load {
    double torque = 0, force_z = 0;
  };
  Load drive(double press, double torque, double seconds) {
    const int steps = static_cast<int>(seconds / dt);
    Load mean;
    int measured = 0;
    for (int i = 0; i < steps; ++i) {
      const btVector3 v = peg->getLinearVelocity(), w = peg->getAngularVelocity();
      peg->applyCentralForce(btVector3(0, 0, -press) - 600.0 * v);
      peg->applyTorque(btVector3(0, 0, -torque) - 0.3 * w);
      world.stepSimulation(dt, 0, dt);
      if (i < steps - steps / 10) continue;
      btVector3 force(0, 0, 0), moment(0, 0, 0);
      const btVector3 axis = X_KP().getOrigin();
      for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
        const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
        const double sign = manifold->getBody0() == peg.get() ? 1 : -1;
        for (int k = 0; k < manifold->getNumContacts(); ++k) {
          const btManifoldPoint& p = manifold->getContactPoint(k);
          const btVector3 f = sign *
                              (p.m_normalWorldOnB * p.getAppliedImpulse() +
                               p.m_lateralFrictionDir1 * p.m_appliedImpulseLateral1 +
                               p.m_lateralFrictionDir2 * p.m_appliedImpulseLateral2) /
                              dt;
          const btVector3 at = sign > 0 ? p.getPositionWorldOnA() : p.getPositionWorldOnB();
          force += f;
          moment += (at - axis).cross(f);
        }
      }
      mean.torque += -moment.z();
      mean.force_z += force.z();
      ++measured;
    }
    mean.torque /= measured;
    mean.force_z /= measured;
    return mean;
  }
};

}  // namespace

TEST_CASE("bayonet in Bullet: pins between the slots rest on the top face", "[sim][contact]") {
  Bare bare(60 * deg, 7.5 * mm);  // pins 1 mm above the top face, half-way between two slots
  const Bare::Load load = bare.drive(20, 0, 0.6);
  INFO("depth " << bare.depth() / mm << " mm, force " << load.force_z << " N");
  CHECK(bare.depth() == Approx(8.5 * mm).margin(0.05 * mm));  // the pins' undersides on the top face
  CHECK(load.force_z == Approx(20 + 1.5 * 9.81).epsilon(0.05));
}

TEST_CASE("bayonet in Bullet: pins over the entries slide down to the slots' foot", "[sim][contact]") {
  Bare bare(0.3 * deg, 7.5 * mm);  // within the entries' clearance
  bare.drive(20, 0, 0.8);
  INFO("depth " << bare.depth() / mm << " mm, twist " << bare.twist() / deg << " deg");
  // On the foot: foot 14 mm - pin radius 1.5 mm + pin height 10 mm.
  CHECK(bare.depth() == Approx(22.5 * mm).margin(0.05 * mm));
}

TEST_CASE("bayonet in Bullet: the turn stops at the slot's end (the torque stop), and a pull is then held",
          "[sim][contact]") {
  Bare bare(0, 22.4 * mm);  // on the foot, in the entries
  bare.drive(5, 0, 0.2);
  const Bare::Load turning = bare.drive(5, 0.3, 0.3);  // on the way round (free: friction only)
  const double mid = bare.twist();
  const Bare::Load stopped = bare.drive(5, 0.3, 1.0);
  INFO("mid-turn twist " << mid / deg << " deg, contact torque " << turning.torque << " N m; stopped at "
                         << bare.twist() / deg << " deg, contact torque " << stopped.torque << " N m");
  CHECK(mid > 5 * deg);
  CHECK(mid < 28 * deg);
  CHECK(std::abs(turning.torque) < 0.15);  // friction: 0.3 x (5 N + the weight) x 15 mm
  // At the stop: 30° and the pin's play in the slot's end (0.25 mm at its end face, 16.5 mm out: 0.9°), and the
  // peg's in the bore.
  CHECK(bare.twist() > 29.5 * deg);
  CHECK(bare.twist() < 32.5 * deg);
  CHECK(stopped.torque == Approx(-0.3).epsilon(0.1));  // the stop carries the applied torque (against it)
  // Pull 40 N: the turn's ceiling holds the pins; the tip rises by the slot's play (0.5 mm) at most.
  const Bare::Load pulled = bare.drive(-40, 0.3, 0.5);
  INFO("pulled: depth " << bare.depth() / mm << " mm, contact force z " << pulled.force_z << " N");
  CHECK(bare.depth() > 21.9 * mm);
  CHECK(pulled.force_z == Approx(-(40 - 1.5 * 9.81)).epsilon(0.05));
}

TEST_CASE("bayonet in Bullet: without the turn, the same pull draws the peg out", "[sim][contact]") {
  Bare bare(0, 22.4 * mm);
  bare.drive(5, 0, 0.2);
  bare.drive(-40, 0, 1.0);
  INFO("depth " << bare.depth() / mm << " mm");
  CHECK(bare.depth() < 0);
}
