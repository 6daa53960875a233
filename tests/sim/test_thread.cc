// SPDX-License-Identifier: Apache-2.0
// The screw thread's geometry (sim/thread.h, sim/contact/thread_profile.h, threaded_hole.h, threaded_peg.h): its
// distances against a brute-force search over the helical surface, its edges on the surfaces, and the threaded peg
// in the threaded hole in a bare Bullet world (no arm, no spring, no controller) through the contact engine:
// screwing in advances a pitch a turn, turning back under a light preload clicks once a turn at the thread's start,
// the shoulder seats, a tilted start cross-threads. Bad input: one line each.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include <btBulletDynamicsCommon.h>

#include "sim/collision_geometry.h"
#include "sim/contact/block_shape.h"
#include "sim/contact/peg_block_algorithm.h"
#include "sim/contact/peg_distance.h"
#include "sim/contact/peg_hole_contact.h"
#include "sim/contact/solver_settings.h"
#include "sim/contact/threaded_hole.h"
#include "sim/contact/threaded_peg.h"
#include "sim/thread.h"

using namespace armmon::sim;
using contact::Vec3;

namespace {

constexpr double mm = 1e-3, deg = M_PI / 180;

const Section& peg_section() {
  static const Section s = Section::make(Circle{0.025});
  return s;
}
// The cell's round peg (25 mm, 80 mm long) and hole (0.25 mm clearance, 25 mm deep, block 60 mm half-width).
ThreadGeometry cell_thread(const ThreadSpec& spec = {}) {
  return thread_geometry(spec, ThreadFit{&peg_section(), 0.080, 0.25e-3, 0.025, 0.060});
}
std::shared_ptr<contact::ThreadedHole> cell_hole(const ThreadGeometry& g) {
  return std::make_shared<contact::ThreadedHole>(g.hole_wave, 0.025, g.countersink, 0.06, 0.05);
}

// The helical surface r = W(s) sampled finely near p: the true distance by brute force (the nearest sampled point,
// refined twice round the best), to compare with the profile's first-order distance.
double brute_distance(const contact::ThreadProfile& w, const Vec3& p) {
  const double P = w.pitch;
  const double theta0 = std::atan2(p.y(), p.x());
  double best = INFINITY, best_u = 0, best_t = theta0, du = P / 400, dt = 0.02;
  double u0 = -P, u1 = P, t0 = theta0 - 0.2, t1 = theta0 + 0.2;
  for (int pass = 0; pass < 4; ++pass) {
    for (double u = u0; u <= u1; u += du) {
      for (double t = t0; t <= t1; t += dt) {
        // The wave's point at phase u (as an (s, r) pair), placed at angle t; z from the phase, nearest p's z.
        const double r = w.wave(u);
        double z = u + P * (t - w.phase) / (2 * M_PI);
        z += P * std::round((p.z() - z) / P);
        const double d = (Vec3(r * std::cos(t), r * std::sin(t), z) - p).norm();
        if (d < best) best = d, best_u = u, best_t = t;
      }
    }
    u0 = best_u - 4 * du, u1 = best_u + 4 * du, t0 = best_t - 4 * dt, t1 = best_t + 4 * dt;
    du /= 8, dt /= 8;
  }
  return best;
}

}  // namespace

TEST_CASE("thread: the profile's distance matches the helical surface's near it", "[quick][contact]") {
  contact::ThreadProfile w;  // M24x3
  CHECK(w.depth() == Approx(1.6238 * mm).epsilon(1e-4));
  CHECK(w.wave(0) == Approx(12 * mm));
  CHECK(w.wave(1.5 * mm) == Approx(12 * mm - w.depth()));
  // On the flank half-way down: zero, with the flank's normal (60° to the axis, tilted by the lead angle).
  const double rho = 12 * mm - 0.5 * w.depth();
  Vec3 n;
  const Vec3 on = w.point(rho, w.flank_phase(rho, 1), 0.4 * mm);
  CHECK(std::abs(w.distance(on, &n)) < 1e-12);
  CHECK(n.norm() == Approx(1).epsilon(1e-12));
  // Points off the surface, inside and out, on crests, flanks and roots, against the brute force.
  double worst = 0;
  for (const Vec3& offset : {Vec3(0.05, 0.02, 0.03), Vec3(-0.1, 0.05, -0.02), Vec3(0.2, -0.1, 0.1), Vec3(-0.02, 0, 0.25)}) {
    for (double s : {0.0, 0.6 * mm, -0.9 * mm, 1.5 * mm, 1.2 * mm}) {
      const double r0 = w.wave(s);
      const Vec3 base = w.point(r0, s, 2 * mm);
      const Vec3 p = base + offset * mm;
      const double d = w.distance(p, nullptr), b = brute_distance(w, p);
      INFO("s " << s / mm << " mm, offset " << offset.transpose() << " mm: " << d / mm << " vs " << b / mm);
      CHECK(std::abs(std::abs(d) - b) < 0.01 * b + 0.5e-6);
      worst = std::max(worst, std::abs(std::abs(d) - b) / b);
      CHECK((d > 0) == (std::hypot(p.x(), p.y()) > w.wave(w.phase_at(p))));
    }
  }
  WARN("the thread's distance within " << worst * 100 << " % of the brute force's (depths up to 0.3 mm)");
  // Its gradient is the distance's: a small step along the normal changes it by the step.
  const Vec3 p = w.point(rho, w.flank_phase(rho, -1), 1 * mm) + Vec3(0.03, 0.01, 0.02) * mm;
  const double d0 = w.distance(p, &n);
  CHECK(w.distance(p + 1e-6 * n, nullptr) - d0 == Approx(1e-6).epsilon(1e-3));
}

TEST_CASE("thread: the hole's and the peg's distances and edges", "[quick][contact]") {
  const ThreadGeometry g = cell_thread();
  const auto hole = cell_hole(g);
  Vec3 n;
  // Above the top face, beside the countersink: free space, the top face's distance.
  CHECK(hole->distance(Vec3(20 * mm, 0, 1 * mm), &n) == Approx(1 * mm).margin(1e-12));
  // In the block beside the hole, 1 mm under the top face and far from the hole: material.
  CHECK(hole->distance(Vec3(20 * mm, 0, -1 * mm), nullptr) < 0);
  // On the axis deep down: in the void, the nut's minor radius (8.9 mm) from its crest at the most.
  CHECK(hole->distance(Vec3(0, 0, -10 * mm), nullptr) > 8.8 * mm);
  // The nut's ridge: a point on its crest flat at r = minor is on the surface.
  const contact::ThreadProfile& hw = g.hole_wave;
  CHECK(std::abs(hole->distance(hw.point(hw.minor_radius(), 1.25 * mm, -10 * mm), &n)) < 1e-12);
  CHECK(n.head<2>().norm() > 0.99);  // radial, towards the axis
  CHECK(n.head<2>().dot(hw.point(1, 1.25 * mm, -10 * mm).head<2>()) < 0);
  // The bottom.
  CHECK(hole->distance(Vec3(0, 0, -25.5 * mm), &n) == Approx(-0.5 * mm).margin(1e-12));
  // Every edge sample lies on the material's surface; the crest edges run down the bore.
  const auto edges = hole->convex_edges(1 * mm, 10 * mm);
  std::size_t points = 0;
  double lowest = 0;
  for (const auto& e : edges) {
    for (const Vec3& q : e.points_K) {
      REQUIRE(std::abs(hole->distance(q, nullptr)) < 1e-9);
      lowest = std::min(lowest, q.z());
      ++points;
    }
  }
  CHECK(lowest < -24 * mm);
  CHECK(points > 2 * 8 * 60);  // two helices of 8 turns at ~66 mm a turn, 1 mm apart
  // The peg: on its crest (10 mm) 3 mm above the tip, its shank beyond the shoulder, the shoulder's face.
  const contact::PegDistance peg(peg_section(), 0.080, 0.0015, contact::PegPins{}, g.peg);
  const contact::ThreadProfile& pw = g.peg.wave;
  CHECK(std::abs(peg.distance(pw.point(10 * mm, 0, -3 * mm), &n)) < 1e-12);
  CHECK(peg.distance(Vec3(13 * mm, 0, -30 * mm), &n) == Approx(0.5 * mm).margin(1e-12));
  CHECK(peg.distance(Vec3(11 * mm, 0, -4.8 * mm), &n) == Approx(0.2 * mm).margin(1e-12));  // under the shoulder
  CHECK(n.isApprox(Vec3(0, 0, 1), 1e-12));
  CHECK(peg.distance(Vec3(0, 0, 0.5 * mm), nullptr) == Approx(0.5 * mm).margin(1e-12));  // below the tip face
  const contact::PegSamples s = contact::sample_threaded_peg(g.peg, 1 * mm, 10 * mm);
  for (const Vec3& q : s.points_P) REQUIRE(std::abs(peg.distance(q, nullptr)) < 1e-9);
  CHECK(s.points_P.size() > 2 * 2 * 55);  // the crest's two helices over 2 turns
}

TEST_CASE("thread: bad input gets one clear line", "[quick][contact]") {
  auto message = [](const ThreadSpec& s) {
    try {
      cell_thread(s);
      return std::string("accepted");
    } catch (const ShapeError& e) {
      return std::string(e.what());
    }
  };
  ThreadSpec s;
  s.pitch = 12 * mm;
  CHECK(message(s) == "thread: pitch 12 mm is larger than a 20 mm thread can carry: its profile, 6.5 mm deep, leaves "
                      "less than half its radius as core (at most 9.24 mm)");
  s = {};
  s.pitch = 0;
  CHECK(message(s) == "thread: pitch must be positive");
  s = {};
  s.major_diameter = 26 * mm;
  CHECK(message(s) == "thread: a 26 mm thread is wider than the 25 mm peg it is cut on");
  s = {};
  s.major_diameter = 24.8 * mm;
  CHECK(message(s) == "thread: a 24.8 mm thread in a hole 0.25 mm wider leaves no shoulder on the 25 mm peg to seat "
                      "(at most 24.5 mm)");
  s = {};
  s.pitch = 0.75 * mm;
  s.length = 6 * mm;
  CHECK(message(s).rfind("thread: the 0.25 mm clearance is half the 0.406 mm deep thread or more", 0) == 0);
  s = {};
  s.length = 3 * mm;
  CHECK(message(s) == "thread: 3 mm of thread is less than one turn past the tip's cone (at least 3.85 mm)");
  s = {};
  s.length = 65 * mm;
  CHECK(message(s).rfind("thread: 65 mm of thread reaches into the gripper's jaws", 0) == 0);
  s = {};
  s.countersink = 0;
  CHECK(message(s) == "thread: countersink must be positive");
  s = {};
  s.length = 24.5 * mm;
  CHECK(message(s).rfind("thread: seated, the tip would stand 24.5 mm deep, on the hole's bottom", 0) == 0);
  try {
    const Section square = Section::make(Rectangle{0.025, 0.025});
    thread_geometry({}, ThreadFit{&square, 0.080, 0.25e-3, 0.025, 0.06});
    FAIL("a square thread was accepted");
  } catch (const ShapeError& e) {
    CHECK(std::string(e.what()) == "thread: the peg must be round (--peg round or (circle D))");
  }
  CHECK_THROWS_WITH(parse_thread("pitch=3,colour=red"), "thread: unknown key 'colour' (pitch, major, length, countersink)");
  CHECK_THROWS_WITH(parse_thread("pitch=fine"), "thread: pitch: expected a number, got 'fine'");
  const ThreadSpec m = parse_thread("M20x2.5");
  CHECK(m.major_diameter == Approx(20 * mm));
  CHECK(m.pitch == Approx(2.5 * mm));
  CHECK(parse_thread(describe_thread(m)).pitch == Approx(2.5 * mm));
  CHECK(describe_thread({}) == "pitch=2.5,major=20,length=5,countersink=1");
}

namespace {

// The threaded peg in the threaded hole, in a bare world: driven by forces (an axial preload net of the weight, a
// torque about its axis), with viscous damping standing in for the arm's compliance, and optionally a stiff
// angular spring holding a tilt (the wrist's rotational stiffness): the contacts alone decide how it turns and
// advances. The default M20x2.5 with 12 mm of thread, so that several turns fit before the shoulder seats.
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
  ThreadGeometry g;
  const double dt = 1e-3, mass = 1.5;
  btQuaternion hold;  // the orientation the angular spring holds (tilt only; the turn is free)
  double tilt = 0;
  double turned = 0, last_twist = 0;  // the turn about the peg's axis, unwrapped

  static ThreadSpec spec() {
    ThreadSpec s;
    s.length = 12 * mm;
    return s;
  }
  double pitch() const { return g.peg.wave.pitch; }
  // The peg upright over the hole (P's z along K's -z), tilted `tilt_angle` about K's x, its tip `depth` down.
  Bare(double depth, double tilt_angle = 0) : g(cell_thread(spec())), tilt(tilt_angle) {
    const PegGeometry geometry{peg_section(), 0.080, 0.0015};
    dispatcher.setDispatcherFlags(0);
    world.setGravity(btVector3(0, 0, -9.81));
    world.getSolverInfo().m_numIterations = 30;
    world.getSolverInfo().m_splitImpulse = true;
    contact::configure_solver(world.getSolverInfo(), dt);
    const Eigen::Vector3d c_P = peg_centroid_P(geometry);
    X_BP = btTransform(btQuaternion::getIdentity(), btVector3(-c_P.x(), -c_P.y(), -c_P.z()));
    btCompoundShape* peg_shape = build_peg_shape(geometry, X_BP, 1e-5, store);
    hold = btQuaternion(btVector3(1, 0, 0), tilt) * btQuaternion(btVector3(1, 0, 0), M_PI);
    const btTransform X_KP(hold, btVector3(0, 0, -depth));
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, peg_shape, btVector3(4.0e-3, 4.0e-3, 1.5e-3));
    info.m_startWorldTransform = X_KP * X_BP.inverse();
    info.m_friction = 0.3;
    peg = std::make_unique<btRigidBody>(info);
    peg->setActivationState(DISABLE_DEACTIVATION);
    auto hole = cell_hole(g);
    btCollisionShape* block_shape = store.make<contact::BlockShape>(hole);
    contact::ContactSettings settings;
    settings.threshold = 0.25e-3 / 4;  // as the cell: a quarter of the clearance
    engine = std::make_unique<contact::PegHoleContact>(hole, peg_section(), 0.080, 0.0015, contact::PegPins{}, g.peg,
                                                       settings);
    registration = std::make_unique<contact::ContactEngineRegistration>(dispatcher, peg.get(), X_BP, *engine);
    btRigidBody::btRigidBodyConstructionInfo block_info(0, nullptr, block_shape);
    block_info.m_friction = 1.0;
    block = std::make_unique<btRigidBody>(block_info);
    world.addRigidBody(peg.get());
    world.addRigidBody(block.get());
    last_twist = twist();
  }
  ~Bare() {
    // THREAD_TRACE=FILE: the trace, for looking at a failure (turned deg, depth mm, force N, torque N m).
    if (const char* file = std::getenv("THREAD_TRACE")) {
      if (FILE* f = std::fopen(file, "w")) {
        for (const Sample& s : trace) std::fprintf(f, "%.3f %.4f %.3f %.4f\n", s.turned / deg, s.depth / mm, s.force_z, s.torque);
        std::fclose(f);
      }
    }
    world.removeRigidBody(peg.get());
    world.removeRigidBody(block.get());
  }
  btTransform X_KP() const { return peg->getWorldTransform() * X_BP; }
  // The tip's depth below the top face along K's z.
  double depth() const { return -X_KP().getOrigin().z(); }
  // The turn about the peg's own axis (positive: screwing in, about the tool's z, clockwise seen from above).
  double twist() const {
    const btVector3 x = X_KP().getBasis().getColumn(0);
    return -std::atan2(x.y(), x.x());
  }
  struct Sample {
    double turned, depth, force_z, torque;  // rad, m, N (the contacts' on the peg along K's z), N m (screwing in)
  };
  std::vector<Sample> trace;
  // `preload` (N, net of the weight) down the hole, `torque` (N m, positive: screwing in) about the peg's axis,
  // for `seconds`; every step's sample is appended to the trace.
  void drive(double preload, double torque, double seconds) {
    const int steps = static_cast<int>(seconds / dt);
    for (int i = 0; i < steps; ++i) {
      const btVector3 v = peg->getLinearVelocity(), w = peg->getAngularVelocity();
      btVector3 axis = X_KP().getBasis().getColumn(2);  // P's z, down the hole
      // The tilt spring: about the horizontal axes only, towards `hold` (a turn about the peg's axis is free).
      const btQuaternion q = X_KP().getRotation();
      const btVector3 a = axis, a_hold = btMatrix3x3(hold).getColumn(2);
      const btVector3 restoring = a.cross(a_hold) * 40.0;  // N m/rad: about the wrist's rotational stiffness
      const btVector3 w_axial = axis * w.dot(axis);
      (void)q;
      peg->applyCentralForce(btVector3(0, 0, mass * 9.81 - preload) - 600.0 * v);
      peg->applyTorque(axis * torque + restoring - 0.3 * w_axial - 2.0 * (w - w_axial));
      world.stepSimulation(dt, 0, dt);
      const double t = twist();
      turned += std::remainder(t - last_twist, 2 * M_PI);
      last_twist = t;
      btVector3 force(0, 0, 0), moment(0, 0, 0);
      const btVector3 centre = X_KP().getOrigin();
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
          moment += (at - centre).cross(f);
        }
      }
      axis = X_KP().getBasis().getColumn(2);
      trace.push_back({turned, depth(), force.z(), moment.dot(axis)});
    }
  }
};

}  // namespace

TEST_CASE("thread in Bullet: set on the thread's start and screwed in, it advances a pitch a turn", "[sim][contact]") {
  Bare bare(1.0 * mm);
  bare.drive(5, 0, 0.3);  // settle on the thread's start
  const double start = bare.depth();
  bare.drive(5, 0.4, 8.0);
  const Bare::Sample& end = bare.trace.back();
  // The advance over the last turn driven (once engaged).
  const Bare::Sample* from = nullptr;
  for (const Bare::Sample& s : bare.trace)
    if (s.turned <= end.turned - 2 * M_PI) from = &s;
  INFO("settled at " << start / mm << " mm; turned " << end.turned / deg << " deg to " << end.depth / mm << " mm");
  REQUIRE(from != nullptr);
  const double per_turn = end.depth - from->depth;
  INFO("the last turn advanced " << per_turn / mm << " mm");
  CHECK(per_turn == Approx(bare.pitch()).margin(0.05 * mm));
  WARN("screwing in: settled at " << start / mm << " mm, " << end.turned / deg << " deg turned in 8 s to "
                                  << end.depth / mm << " mm; last turn " << per_turn / mm << " mm");
}

TEST_CASE("thread in Bullet: turned back under a light preload, it clicks once a turn at the thread's start",
          "[sim][contact]") {
  // Engaged a turn deep (the peg's groove on the nut's ridge: depth = 2 pitches at no twist).
  Bare bare(5.0 * mm);
  bare.drive(5, 0, 0.3);
  bare.drive(5, -0.6, 14.0);
  // Unscrewing, the peg rises a pitch a turn until its thread's start meets the nut's; from then on it rides up the
  // two starts' chamfered ramps and, once a turn, drops off them: the click. Seen as the depth growing by more than
  // 0.3 mm within a tenth of a turn while turning back, the contacts' axial force falling below half the preload
  // (the peg falls free) and taken again by the nut's start.
  std::vector<double> clicks;
  double dip = INFINITY, after = INFINITY;
  const std::vector<Bare::Sample>& t = bare.trace;
  for (std::size_t i = 0, j = 0; i < t.size(); ++i) {
    while (t[j].turned - t[i].turned > 0.1 * 2 * M_PI) ++j;  // turning back: turned decreases
    if (t[i].depth - t[j].depth > 0.3 * mm && (clicks.empty() || t[i].turned < clicks.back() - M_PI)) {
      clicks.push_back(t[i].turned);
      double low = INFINITY;
      for (std::size_t k = j; k <= i; ++k) low = std::min(low, t[k].force_z);
      dip = std::min(dip, low);
      after = std::min(after, t[std::min(t.size() - 1, i + 300)].force_z);
    }
  }
  const double turns = -(t.back().turned - t.front().turned) / (2 * M_PI);
  std::string at;
  for (double c : clicks) at += " " + std::to_string(static_cast<int>(std::lround(c / deg)));
  INFO("turned back " << turns << " turns; clicks at" << at << " deg; the axial contact force dipped to " << dip
                      << " N, and was " << after << " N 0.3 s after (at the least); depth " << t.back().depth / mm
                      << " mm");
  REQUIRE(turns > 3.5);
  REQUIRE(clicks.size() >= 2);
  // Once a turn: consecutive clicks a turn apart.
  for (std::size_t k = 1; k < clicks.size(); ++k) CHECK(std::abs(clicks[k - 1] - clicks[k] - 2 * M_PI) < 15 * deg);
  CHECK(dip < 0.5 * 5);      // the preload (5 N) let go
  CHECK(after > 0.6 * 5);    // and taken again by the thread's start
  CHECK(t.back().depth < 4 * mm);  // on the start, not screwed in
  WARN("turning back: " << turns << " turns, clicks at" << at << " deg; the axial force dipped to " << dip
                        << " N, " << after << " N after");
}

TEST_CASE("thread in Bullet: screwed in to the shoulder, it seats and the torque rises there", "[sim][contact]") {
  Bare bare(7.5 * mm);  // three pitches: engaged, 4.5 mm from the seat
  bare.drive(5, 0, 0.3);
  bare.drive(5, 0.6, 8.0);
  const std::vector<Bare::Sample>& t = bare.trace;
  const double seated = bare.g.seated_depth;
  std::size_t at = 0;
  while (at < t.size() && t[at].depth < seated - 0.05 * mm) ++at;
  REQUIRE(at < t.size());
  REQUIRE(at > 1000);
  // Before the seat: friction's torque (the flanks under the preload). At the seat the turn goes on through the
  // thread's axial play (0.29 mm: 42 degrees) while the peg's flanks cross to the nut's other flanks, and then the
  // contacts take the applied torque: within 60 degrees of turning.
  double before = 0;
  for (std::size_t i = at - 1000; i < at; ++i) before -= t[i].torque / 1000;
  double peak = 0;
  for (std::size_t i = at; i < t.size() && t[i].turned < t[at].turned + 60 * deg; ++i) peak = std::max(peak, -t[i].torque);
  INFO("seated at " << t[at].depth / mm << " mm (" << seated / mm << " nominal) after " << t[at].turned / deg
                    << " deg; resisting torque " << before << " N m before, " << peak << " N m within 60 deg after");
  CHECK(t[at].depth == Approx(seated).margin(0.05 * mm));
  CHECK(before < 0.05);
  CHECK(peak > 0.3);
  WARN("seat: " << t[at].depth / mm << " mm after " << t[at].turned / deg << " deg, resisting " << before << " N m before, "
                << peak << " N m within 60 deg; held at 0.6 N m to the end it crept to " << t.back().depth / mm
                << " mm and " << (t.back().turned - t[at].turned) / deg << " deg more");
}

TEST_CASE("thread in Bullet: a tilted start cross-threads: too much torque for too little advance",
          "[sim][contact]") {
  // Tilted 8 degrees (held there by a stiff spring, as the wrist would), tip in the countersink; beside it the
  // same start upright.
  auto run = [](double tilt, double* turns, double* advance, double* resisting) {
    Bare bare(1.0 * mm, tilt);
    bare.drive(5, 0, 0.3);
    const double start = bare.depth();
    bare.drive(5, 0.4, 6.0);
    *turns = bare.trace.back().turned / (2 * M_PI);
    *advance = bare.depth() - start;
    *resisting = 0;  // the contacts' mean torque against the turn over the last 4 s
    for (std::size_t i = bare.trace.size() - 4000; i < bare.trace.size(); ++i) *resisting -= bare.trace[i].torque / 4000;
  };
  double turns, advance, resisting, turns0, advance0, resisting0;
  run(8 * deg, &turns, &advance, &resisting);
  run(0, &turns0, &advance0, &resisting0);
  INFO("tilted: turned " << turns << " turns, advanced " << advance / mm << " mm, resisting torque " << resisting
                         << " N m; upright: " << turns0 << " turns, " << advance0 / mm << " mm, " << resisting0 << " N m");
  // Upright: a pitch a turn (less the start's settling) at friction's torque. Tilted: far less than a pitch a
  // turn, and more torque (1.8 times, measured: docs/thread.md; the advance is the clear signature).
  CHECK(advance0 > 0.8 * 2.5 * mm * turns0 - 1 * mm);
  CHECK(advance < 0.3 * 2.5 * mm * std::max(turns, 1.0));
  CHECK(resisting > 1.2 * resisting0);
  WARN("cross-threaded (8 deg): " << turns << " turns in 6 s, " << advance / mm << " mm, resisting " << resisting
                                  << " N m; upright " << turns0 << " turns, " << advance0 / mm << " mm, " << resisting0
                                  << " N m");
}
