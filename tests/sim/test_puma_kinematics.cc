// SPDX-License-Identifier: Apache-2.0
// PUMA 560 kinematics (sim/puma_kinematics.h): FK against Corke's numbers and an independent DH product, the closed
// form IK in all eight configurations, limits, singularities and the Jacobian.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "sim/puma_kinematics.h"

using armmon::JointVector;
using armmon::Matrix6;
using armmon::Pose;
using namespace armmon::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

JointVector joints(double q1, double q2, double q3, double q4, double q5, double q6) {
  return (JointVector() << q1, q2, q3, q4, q5, q6).finished();
}

const JointVector kQz = JointVector::Zero();
const JointVector kQr = joints(0, kPi / 2, -kPi / 2, 0, 0, 0);
const JointVector kQn = joints(0, kPi / 4, kPi, 0, kPi / 4, 0);

// Corke's table typed in again, and the link transform built from elementary motions rather than written out, so
// that a slip in either the table or the closed-form link matrix shows.
Eigen::Matrix4d reference_fk(const JointVector& q, int links = 6) {
  const double d[6] = {0, 0, 0.15005, 0.4318, 0, 0};
  const double a[6] = {0, 0.4318, 0.0203, 0, 0, 0};
  const double alpha[6] = {kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0};
  Eigen::Affine3d X = Eigen::Affine3d::Identity();
  for (int i = 0; i < links; ++i) {
    X = X * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]) *
        Eigen::Translation3d(a[i], 0, 0) * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
  }
  return X.matrix();
}

JointVector random_within_limits(std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < 6; ++i) {
    std::uniform_real_distribution<double> range(puma560_dh()[i].q_min, puma560_dh()[i].q_max);
    q[i] = range(rng);
  }
  return q;
}

double translation_error(const Pose& a, const Pose& b) { return (a.translation() - b.translation()).norm(); }

double rotation_error(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// The largest |a_i - b_i| with each difference taken modulo 2 pi.
double angle_distance(const JointVector& a, const JointVector& b) {
  double worst = 0;
  for (int i = 0; i < 6; ++i) worst = std::max(worst, std::abs(std::remainder(a[i] - b[i], 2 * kPi)));
  return worst;
}

bool has_representative_within_limits(double angle, int joint) {
  const DhParameters& p = puma560_dh()[joint];
  for (int k = -3; k <= 3; ++k) {
    const double candidate = angle + 2 * kPi * k;
    if (candidate >= p.q_min && candidate <= p.q_max) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("the DH table is Corke's, with the limits of design section 6", "[quick][kinematics]") {
  const auto& dh = puma560_dh();
  const double d[6] = {0, 0, 0.15005, 0.4318, 0, 0};
  const double a[6] = {0, 0.4318, 0.0203, 0, 0, 0};
  const double alpha[6] = {kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0};
  const double min_deg[6] = {-160, -45, -225, -110, -100, -266};
  const double max_deg[6] = {160, 225, 45, 170, 100, 266};
  for (int i = 0; i < 6; ++i) {
    INFO("joint " << i + 1);
    CHECK(dh[i].d == d[i]);
    CHECK(dh[i].a == a[i]);
    CHECK(dh[i].alpha == Approx(alpha[i]));
    CHECK(dh[i].q_min == Approx(min_deg[i] * kDeg));
    CHECK(dh[i].q_max == Approx(max_deg[i] * kDeg));
  }
}

TEST_CASE("FK reproduces Corke's flange positions at qz, qr and qn", "[quick][kinematics]") {
  const double tolerance = 1e-4;  // m: Corke prints four or five digits
  CHECK(translation_error(puma_fk(kQz), Pose(Eigen::Translation3d(0.4521, -0.15005, 0.4318))) < tolerance);
  CHECK(translation_error(puma_fk(kQr), Pose(Eigen::Translation3d(0.0203, -0.15005, 0.8636))) < tolerance);
  CHECK(translation_error(puma_fk(kQn), Pose(Eigen::Translation3d(0.5963, -0.15005, -0.01435))) < tolerance);
  // qn points the flange's z along the base's +x, its y along +y.
  Eigen::Matrix3d R_qn;
  R_qn << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  CHECK((puma_fk(kQn).linear() - R_qn).norm() < 1e-12);
  CHECK(puma_fk(kQz).linear().isIdentity(1e-12));
}

TEST_CASE("FK agrees with an independent DH product at random joint angles", "[quick][kinematics]") {
  std::mt19937_64 rng(560);
  std::uniform_real_distribution<double> any_angle(-2 * kPi, 2 * kPi);
  for (int n = 0; n < 1000; ++n) {
    JointVector q;
    for (int i = 0; i < 6; ++i) q[i] = any_angle(rng);
    const std::array<Pose, 7> frames = puma_fk_frames(q);
    REQUIRE(frames[0].matrix().isIdentity(0));
    for (int i = 1; i <= 6; ++i) REQUIRE((frames[i].matrix() - reference_fk(q, i)).norm() < 1e-12);
    REQUIRE((puma_fk(q).matrix() - frames[6].matrix()).norm() < 1e-12);
  }
}

TEST_CASE("configuration names round trip, malformed names are refused", "[quick][kinematics]") {
  const auto all = all_configurations();
  const char* expected[8] = {"lun", "luf", "ldn", "ldf", "run", "ruf", "rdn", "rdf"};
  for (int i = 0; i < 8; ++i) {
    CHECK(configuration_name(all[i]) == expected[i]);
    const auto parsed = parse_configuration(expected[i]);
    REQUIRE(parsed);
    CHECK(*parsed == all[i]);
  }
  const ArmConfiguration defaults;
  CHECK(configuration_name(defaults) == "lun");  // Corke's default
  CHECK(parse_configuration("RUN") == parse_configuration("run"));
  CHECK(parse_configuration("nul") == parse_configuration("lun"));
  for (const char* bad : {"", "lu", "lunf", "llu", "lux", "l u", "xyz", "lunn"}) {
    INFO("\"" << bad << "\"");
    CHECK_FALSE(parse_configuration(bad));
  }
}

TEST_CASE("the named poses are in the configurations Corke gives them", "[quick][kinematics]") {
  CHECK(configuration_name(configuration_of(kQn)) == "run");
  CHECK(configuration_name(configuration_of(kQz)) == "rdn");  // the forearm points up from a level upper arm
  const IkResult run = puma_ik(puma_fk(kQn), *parse_configuration("run"));
  REQUIRE(run.status == IkStatus::ok);
  CHECK(angle_distance(run.q, kQn) < 1e-12);
  // Corke, Robotics, Vision and Control (2nd ed.): p560.ikine6s(p560.fkine(qn)) in the default 'lun'.
  const IkResult lun = puma_ik(puma_fk(kQn), *parse_configuration("lun"));
  REQUIRE(lun.status == IkStatus::ok);
  CHECK(angle_distance(lun.q, joints(2.6486, -3.9270, 0.0940, 2.5326, 0.9743, 0.3734)) < 1e-4);
}

TEST_CASE("IK of FK(q) in configuration_of(q) returns q, for 1000 random q in each configuration",
          "[quick][kinematics]") {
  std::mt19937_64 rng(1987);
  int count[8] = {};
  int draws = 0;
  double worst_joint_error = 0;
  while (*std::min_element(count, count + 8) < 1000) {
    REQUIRE(++draws < 1000000);  // every configuration occurs within the limits
    const JointVector q = random_within_limits(rng);
    const ArmConfiguration c = configuration_of(q);
    const int index = (c.left_arm ? 0 : 4) + (c.elbow_up ? 0 : 2) + (c.wrist_flip ? 1 : 0);
    if (count[index] >= 1000) continue;
    ++count[index];
    INFO("q = " << q.transpose() << " in " << configuration_name(c));
    const IkResult ik = puma_ik(puma_fk(q), c);
    REQUIRE(ik.status == IkStatus::ok);
    REQUIRE(ik.joint == -1);
    REQUIRE(within_limits(ik.q));
    // 1e-8 rad, not 1e-12: near the elbow's stretch the law of cosines' acos amplifies round-off (1.6e-10
    // worst seen in 200000 draws).
    REQUIRE(angle_distance(ik.q, q) < 1e-8);
    worst_joint_error = std::max(worst_joint_error, angle_distance(ik.q, q));
  }
  INFO("worst joint error " << worst_joint_error << " rad over " << draws << " draws");
  CHECK(worst_joint_error < 1e-8);
}

TEST_CASE("IK in each of the 8 configurations reproduces the pose whenever it succeeds", "[quick][kinematics]") {
  std::mt19937_64 rng(42);
  for (const ArmConfiguration c : all_configurations()) {
    int ok = 0;
    int limited = 0;
    for (int n = 0; n < 1000; ++n) {
      const JointVector q = random_within_limits(rng);
      const Pose X_0F = puma_fk(q);
      const IkResult ik = puma_ik(X_0F, c);
      INFO(configuration_name(c) << " for q = " << q.transpose());
      // Every pose the arm reaches is reachable in all eight configurations, limits aside.
      REQUIRE(ik.status != IkStatus::unreachable);
      const Pose X_ik = puma_fk(ik.q);
      REQUIRE(translation_error(X_ik, X_0F) < 1e-9);
      REQUIRE(rotation_error(X_ik, X_0F) < 1e-9);
      if (ik.status == IkStatus::ok) {
        ++ok;
        REQUIRE(ik.joint == -1);
        REQUIRE(within_limits(ik.q));
        REQUIRE(configuration_of(ik.q) == c);
      } else {
        ++limited;
        REQUIRE(ik.joint >= 0);
        REQUIRE(ik.joint <= 4);  // joint 6 spans 532 degrees: every angle fits
        REQUIRE_FALSE(has_representative_within_limits(ik.q[ik.joint], ik.joint));
        for (int i = 0; i < ik.joint; ++i) REQUIRE(has_representative_within_limits(ik.q[i], i));
      }
    }
    INFO(configuration_name(c) << ": " << ok << " ok, " << limited << " beyond a limit");
    CHECK(ok > 50);
  }
}

TEST_CASE("unreachable poses are rejected", "[quick][kinematics]") {
  const Eigen::Matrix3d R_qn = puma_fk(kQn).linear();
  auto pose_at = [&](double x, double y, double z) {
    Pose X = Pose::Identity();
    X.linear() = R_qn;
    X.translation() = Eigen::Vector3d(x, y, z);
    return X;
  };
  const Pose far_away[] = {pose_at(2, 0, 0), pose_at(0, -2, 0.3), pose_at(0.3, 0.4, 2), pose_at(-1.2, -1.2, -1)};
  // Within d3 = 0.15005 m of joint 1's axis, the shoulder offset keeps the wrist centre out.
  const Pose dead_zone[] = {pose_at(0.05, 0.02, 0.3), pose_at(0, 0, 0.5), pose_at(-0.1, 0.1, -0.2),
                            pose_at(0.15, 0, 0)};
  const double nan = std::nan("");
  for (const ArmConfiguration c : all_configurations()) {
    INFO(configuration_name(c));
    for (const Pose& X : far_away) CHECK(puma_ik(X, c).status == IkStatus::unreachable);
    for (const Pose& X : dead_zone) {
      const IkResult ik = puma_ik(X, c);
      CHECK(ik.status == IkStatus::unreachable);
      CHECK(ik.joint == -1);
      CHECK(ik.q.isZero(0));
    }
    CHECK(puma_ik(pose_at(nan, 0, 0.3), c).status == IkStatus::unreachable);
  }
  CHECK(std::string(to_string(IkStatus::unreachable)) == "unreachable");
  CHECK(std::string(to_string(IkStatus::joint_limit)) == "joint-limit");
}

TEST_CASE("joint-limit violations name the joint", "[quick][kinematics]") {
  const JointVector base = joints(0.2, 0.6, -2.8, 0.4, 0.7, 0.3);  // "run", well inside every limit
  REQUIRE(within_limits(base));
  // For each of joints 1..5 an angle with no 2 pi representative in range. Joint 6 spans 532 degrees: none.
  const double outside[5] = {170 * kDeg, -60 * kDeg, 60 * kDeg, 175 * kDeg, 110 * kDeg};
  for (int j = 0; j < 5; ++j) {
    JointVector q = base;
    q[j] = outside[j];
    INFO("joint " << j + 1 << " at " << outside[j] / kDeg << " deg, q = " << q.transpose());
    int violating = -1;
    CHECK_FALSE(within_limits(q, &violating));
    CHECK(violating == j);
    const IkResult ik = puma_ik(puma_fk(q), configuration_of(q));
    CHECK(ik.status == IkStatus::joint_limit);
    CHECK(ik.joint == j);
    CHECK(angle_distance(ik.q, q) < 1e-9);  // the solution it found, for diagnostics
  }
  // qn's flipped wrist needs q4 = 180 degrees, beyond its 170.
  const IkResult ruf = puma_ik(puma_fk(kQn), *parse_configuration("ruf"));
  CHECK(ruf.status == IkStatus::joint_limit);
  CHECK(ruf.joint == 3);
}

TEST_CASE("within_limits is inclusive and names the first joint out of range", "[quick][kinematics]") {
  JointVector at_min, at_max;
  for (int i = 0; i < 6; ++i) {
    at_min[i] = puma560_dh()[i].q_min;
    at_max[i] = puma560_dh()[i].q_max;
  }
  CHECK(within_limits(at_min));
  CHECK(within_limits(at_max));
  JointVector q = at_max;
  q[2] += 1e-6;
  q[4] += 1e-6;
  int violating = -1;
  CHECK_FALSE(within_limits(q, &violating));
  CHECK(violating == 2);
  q = JointVector::Zero();
  q[5] = std::nan("");
  CHECK_FALSE(within_limits(q, &violating));
  CHECK(violating == 5);
}

TEST_CASE("puma_ik_near keeps each joint on the 2 pi representative nearest the previous solution",
          "[quick][kinematics]") {
  const ArmConfiguration run = *parse_configuration("run");
  // Joint 6 swept from 150 to 260 degrees: past 180 puma_ik wraps it to negative angles, ik_near follows.
  JointVector previous = joints(0.2, 0.6, -2.8, 0.4, 0.7, 150 * kDeg);
  for (double q6_deg = 150; q6_deg <= 260; q6_deg += 2) {
    JointVector q = previous;
    q[5] = q6_deg * kDeg;
    const IkResult near = puma_ik_near(puma_fk(q), run, previous);
    REQUIRE(near.status == IkStatus::ok);
    REQUIRE((near.q - q).cwiseAbs().maxCoeff() < 1e-9);
    previous = near.q;
  }
  JointVector q = previous;
  q[5] = 250 * kDeg;
  CHECK(puma_ik(puma_fk(q), run).q[5] == Approx(-110 * kDeg));  // the representative nearest 0
  // A non-finite q_near reads as zero.
  JointVector bad_near = JointVector::Zero();
  bad_near[1] = std::nan("");
  CHECK((puma_ik_near(puma_fk(q), run, bad_near).q - puma_ik(puma_fk(q), run).q).norm() < 1e-12);
}

TEST_CASE("at the wrist singularity q4 stays where it was and q6 takes the rotation", "[quick][kinematics]") {
  const JointVector q = joints(0.3, 0.5, -2.5, 0.9, 0, 0.4);  // q5 = 0: axes 4 and 6 aligned
  const Pose X_0F = puma_fk(q);
  for (const char* name : {"run", "ruf"}) {
    INFO(name);
    const ArmConfiguration c = *parse_configuration(name);
    const IkResult plain = puma_ik(X_0F, c);
    REQUIRE(plain.status == IkStatus::ok);
    CHECK(plain.q[3] == 0);
    CHECK(std::abs(plain.q[4]) < 1e-9);
    CHECK(std::remainder(plain.q[5] - (q[3] + q[5]), 2 * kPi) == Approx(0).margin(1e-9));
    CHECK(translation_error(puma_fk(plain.q), X_0F) < 1e-9);
    CHECK(rotation_error(puma_fk(plain.q), X_0F) < 1e-9);

    JointVector q_near = q;
    q_near[3] = 0.7;
    const IkResult near = puma_ik_near(X_0F, c, q_near);
    REQUIRE(near.status == IkStatus::ok);
    CHECK(near.q[3] == 0.7);
    CHECK(translation_error(puma_fk(near.q), X_0F) < 1e-9);
    CHECK(rotation_error(puma_fk(near.q), X_0F) < 1e-9);
  }
}

TEST_CASE("the Jacobian matches finite differences of FK", "[quick][kinematics]") {
  std::mt19937_64 rng(7);
  const double h = 1e-6;  // rad
  for (int n = 0; n < 200; ++n) {
    const JointVector q = random_within_limits(rng);
    const Matrix6 J = puma_jacobian(q);
    Matrix6 numeric;
    for (int i = 0; i < 6; ++i) {
      JointVector plus = q, minus = q;
      plus[i] += h;
      minus[i] -= h;
      const Pose X_plus = puma_fk(plus), X_minus = puma_fk(minus);
      numeric.block<3, 1>(0, i) = (X_plus.translation() - X_minus.translation()) / (2 * h);
      const Eigen::AngleAxisd turn(X_plus.linear() * X_minus.linear().transpose());  // in frame 0
      numeric.block<3, 1>(3, i) = turn.axis() * turn.angle() / (2 * h);
    }
    INFO("q = " << q.transpose());
    REQUIRE((J - numeric).cwiseAbs().maxCoeff() < 1e-8);
  }
}

TEST_CASE("manipulability vanishes at the singularities and not at qn", "[quick][kinematics]") {
  const double at_qn = manipulability(kQn);
  CHECK(at_qn > 1e-2);
  // Wrist: q5 = 0.
  CHECK(manipulability(joints(0.3, 0.5, -2.5, 0.9, 0, 0.4)) < 1e-12 * at_qn);
  CHECK(manipulability(joints(0.3, 0.5, -2.5, 0.9, 1e-4, 0.4)) < 1e-3 * at_qn);
  // Elbow: the forearm in line with the upper arm, q3 = -atan2(d4, a3).
  CHECK(manipulability(joints(0.3, 0.5, -std::atan2(0.4318, 0.0203), 0.9, 0.7, 0.4)) < 1e-12 * at_qn);
  // Shoulder: the wrist centre on the cylinder of radius d3 about joint 1's axis (r = 0): upper arm vertical,
  // forearm leaning back by atan2(a3, d4) so the elbow offset a3 cancels.
  CHECK(manipulability(joints(0.3, kPi / 2, std::atan2(0.0203, 0.4318) - kPi / 2, 0.9, 0.7, 0.4)) < 1e-12 * at_qn);
  // sqrt(det(J J^T)) as documented.
  const Matrix6 J = puma_jacobian(kQn);
  CHECK(at_qn == Approx(std::sqrt((J * J.transpose()).determinant())).epsilon(1e-9));
}
