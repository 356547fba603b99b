// DARwIn-OP leg IK/FK: identities, rejections, and the servo-convention mapping checked against
// an FK built directly from darwin-op-model.md table 5.2.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "darwin/controller/leg_kinematics.hpp"

using namespace darwin::controller;

namespace {

constexpr double kPi = std::numbers::pi;

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

// Random joint vector inside the (intersection) limits, on the IK's branch: knee flexed a little
// (the straight knee is singular) and the hip above the ankle in the foot frame.
LegAngles random_angles(std::mt19937& rng, const std::array<JointRange, 6>& lim) {
  for (;;) {
    LegAngles q;
    for (int j = 0; j < 6; ++j) {
      std::uniform_real_distribution<double> u(lim[j].min, lim[j].max);
      q[j] = u(rng);
    }
    if (q[3] < 0.05) continue;
    if (std::abs(q[3] / 2 + q[4]) > kPi / 2 - 0.05) continue;
    return q;
  }
}

// FK from table 5.2: world anchors/axes at the zero pose (torso origin at z = 0.3417), servo
// angles as right-hand rotations of each child about its listed axis. Product of exponentials.
Eigen::Isometry3d servo_fk(Foot side, const std::array<double, 6>& servo) {
  const double s = side_sign(side);
  const Eigen::Vector3d hip(-0.005, s * 0.037, 0.2195), knee(-0.005, s * 0.037, 0.1265),
      ankle(-0.005, s * 0.037, 0.0335);
  const bool left = side == Foot::Left;
  const Eigen::Vector3d axes[6] = {
      {0, 0, -1},                                        // PelvY
      {-1, 0, 0},                                        // PelvR / PelvL
      left ? Eigen::Vector3d(0, -1, 0) : Eigen::Vector3d(0, 1, 0),  // LegUpper
      left ? Eigen::Vector3d(0, -1, 0) : Eigen::Vector3d(0, 1, 0),  // LegLower
      left ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(0, -1, 0),  // Ankle
      {1, 0, 0},                                         // Foot
  };
  const Eigen::Vector3d anchors[6] = {hip, hip, hip, knee, ankle, ankle};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int j = 0; j < 6; ++j) {
    Eigen::Isometry3d G = Eigen::Isometry3d::Identity();
    G.linear() = Eigen::AngleAxisd(servo[j], axes[j]).matrix();
    G.translation() = anchors[j] - G.linear() * anchors[j];
    T = T * G;
  }
  Eigen::Isometry3d sole0 = Eigen::Isometry3d::Identity();
  sole0.translation() = Eigen::Vector3d(-0.005, s * 0.037, 0.0);
  Eigen::Isometry3d torso0 = Eigen::Isometry3d::Identity();
  torso0.translation() = Eigen::Vector3d(0, 0, 0.3417);
  return torso0.inverse() * T * sole0;  // sole in the torso frame
}

}  // namespace

TEST(LegKinematics, ZeroPoseMatchesModel) {
  for (Foot f : {Foot::Left, Foot::Right}) {
    const auto T = leg_forward_kinematics(f, {});
    EXPECT_NEAR(T.translation().x(), -0.005, 1e-15);
    EXPECT_NEAR(T.translation().y(), side_sign(f) * 0.037, 1e-15);
    EXPECT_NEAR(T.translation().z(), -0.3417, 1e-15);  // standing height, section 5.4
    EXPECT_TRUE(T.linear().isIdentity(1e-15));
  }
}

TEST(LegKinematics, IkOfFkIsIdentity) {
  std::mt19937 rng(42);
  const auto limits = LegJointLimits::from_reference();
  int n = 0;
  for (Foot f : {Foot::Left, Foot::Right}) {
    for (int i = 0; i < 5000; ++i) {
      const LegAngles q = random_angles(rng, limits.of(f));
      const auto ik = leg_inverse_kinematics(f, leg_forward_kinematics(f, q), {}, &limits);
      ASSERT_TRUE(ik.ok()) << to_string(ik.status) << " sample " << i;
      for (int j = 0; j < 6; ++j) ASSERT_NEAR(ik.q[j], q[j], 1e-9) << "joint " << j << " sample " << i;
      ++n;
    }
  }
  EXPECT_EQ(n, 10000);
}

TEST(LegKinematics, FkOfIkIsIdentity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-0.09, 0.09), uy(-0.06, 0.06), uz(-0.34, -0.22),
      ua(-0.4, 0.4);
  const auto limits = LegJointLimits::from_reference();
  int solved = 0;
  for (int i = 0; i < 10000; ++i) {
    const Foot f = i % 2 ? Foot::Left : Foot::Right;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(ua(rng), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(ua(rng), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(ua(rng), Eigen::Vector3d::UnitX()))
                     .matrix();
    T.translation() = Eigen::Vector3d(ux(rng), side_sign(f) * 0.037 + uy(rng), uz(rng));
    const auto ik = leg_inverse_kinematics(f, T, {}, &limits);
    for (double v : ik.q) ASSERT_TRUE(std::isfinite(v));
    if (!ik.ok()) continue;
    ASSERT_LT(pose_error(leg_forward_kinematics(f, ik.q), T), 1e-9) << "sample " << i;
    ++solved;
  }
  EXPECT_GT(solved, 3000);  // most of that box is reachable
}

TEST(LegKinematics, RejectsUnreachablePoses) {
  const auto limits = LegJointLimits::from_reference();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-0.005, 0.037, -0.1222 - 0.2195 - 0.001);  // 1 mm too low
  auto r = leg_inverse_kinematics(Foot::Left, T, {}, &limits);
  EXPECT_EQ(r.status, IkStatus::OutOfReach);
  T.translation() = Eigen::Vector3d(0.3, 0.0, -0.2);
  EXPECT_EQ(leg_inverse_kinematics(Foot::Right, T, {}, &limits).status, IkStatus::OutOfReach);
  T.translation() = Eigen::Vector3d(-0.005, 0.037, -0.1222 - 0.0335);  // ankle at the hip
  EXPECT_EQ(leg_inverse_kinematics(Foot::Left, T).status, IkStatus::TooClose);
  T.translation() = Eigen::Vector3d(std::nan(""), 0, -0.3);
  EXPECT_EQ(leg_inverse_kinematics(Foot::Left, T).status, IkStatus::NonFinite);
  // Reachable geometrically but the foot yawed 2 rad: hip yaw limit.
  T.translation() = Eigen::Vector3d(-0.005, 0.037, -0.31);
  T.linear() = Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()).matrix();
  r = leg_inverse_kinematics(Foot::Left, T, {}, &limits);
  EXPECT_EQ(r.status, IkStatus::JointLimit);
  EXPECT_EQ(r.joint, static_cast<int>(LegJoint::HipYaw));
  EXPECT_TRUE(leg_inverse_kinematics(Foot::Left, T).ok());  // fine without limits
  for (double v : r.q) EXPECT_TRUE(std::isfinite(v));
}

TEST(LegKinematics, ServoConventionMatchesTable52) {
  std::mt19937 rng(99);
  const auto limits = LegJointLimits::from_reference();
  for (Foot f : {Foot::Left, Foot::Right}) {
    for (int i = 0; i < 2000; ++i) {
      const LegAngles q = random_angles(rng, limits.of(f));
      std::array<double, 6> servo;
      for (int j = 0; j < 6; ++j) {
        servo[j] = ik_to_servo_angle(f, static_cast<LegJoint>(j), q[j]);
        ASSERT_DOUBLE_EQ(servo_to_ik_angle(f, static_cast<LegJoint>(j), servo[j]), q[j]);
      }
      ASSERT_LT(pose_error(servo_fk(f, servo), leg_forward_kinematics(f, q)), 1e-12);
    }
  }
}

TEST(LegKinematics, RobotisWalkReadyPoseIsMirrorSymmetric) {
  // Page 9 "walkready" servo counts, IDs 7..18 (dynamixel-cm730-mx28.md 5.3).
  const int counts[12] = {2048, 2048, 2052, 2044, 1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039};
  LegAngles l{}, r{};
  for (int k = 0; k < 12; ++k) {
    const auto& s = leg_servo_table()[k];
    ASSERT_EQ(s.id, 7 + k);
    const double servo = (counts[k] - 2048) * 0.088 * kPi / 180;
    (s.side == Foot::Left ? l : r)[static_cast<int>(s.joint)] = servo_to_ik_angle(s.side, s.joint, servo);
  }
  EXPECT_GT(l[3], 0.9);  // knees flexed ~53 deg, positive in the IK convention on both sides
  EXPECT_GT(r[3], 0.9);
  const auto Tl = leg_forward_kinematics(Foot::Left, l), Tr = leg_forward_kinematics(Foot::Right, r);
  EXPECT_NEAR(Tl.translation().x(), Tr.translation().x(), 1e-3);
  EXPECT_NEAR(Tl.translation().y(), -Tr.translation().y(), 2e-3);
  EXPECT_NEAR(Tl.translation().z(), Tr.translation().z(), 1e-3);
  // Hip + knee + ankle pitch = -13 deg: the ROBOTIS hip_pitch_offset leans the torso forward.
  EXPECT_NEAR((l[2] + l[3] + l[4]) * 180 / kPi, -13.0, 0.5);
  EXPECT_NEAR((r[2] + r[3] + r[4]) * 180 / kPi, -13.0, 0.5);
  // The framework's own IK: hip 20 mm below straight (z_offset), i.e. ~0.1995 m hip to sole.
  EXPECT_NEAR(-0.1222 - Tl.translation().z(), 0.1995, 0.01);
}

TEST(LegKinematics, LimitTablesAreConsistent) {
  for (auto src : {LimitSource::RobotisFramework, LimitSource::Webots, LimitSource::Intersection}) {
    const auto lim = LegJointLimits::from_reference(src);
    for (int j = 0; j < 6; ++j) {
      EXPECT_LT(lim.left[j].min, lim.left[j].max);
      EXPECT_LT(lim.right[j].min, lim.right[j].max);
      EXPECT_TRUE(lim.left[j].contains(0.0)) << j;  // the zero pose is legal
    }
    // Knee flexion is positive on both legs in the IK convention.
    EXPECT_GT(lim.left[3].max, 2.0);
    EXPECT_GT(lim.right[3].max, 2.0);
  }
  const auto rob = LegJointLimits::from_reference(LimitSource::RobotisFramework);
  // R knee CW/CCW -6/130 deg, dir +1; L knee -130/6 deg, dir -1: same IK range.
  EXPECT_NEAR(rob.right[3].min, -6 * kPi / 180, 1e-12);
  EXPECT_NEAR(rob.left[3].min, -6 * kPi / 180, 1e-12);
  EXPECT_NEAR(rob.left[3].max, 130 * kPi / 180, 1e-12);
  const auto both = LegJointLimits::from_reference(LimitSource::Intersection);
  const auto web = LegJointLimits::from_reference(LimitSource::Webots);
  for (int j = 0; j < 6; ++j) {
    EXPECT_GE(both.left[j].min, std::max(rob.left[j].min, web.left[j].min) - 1e-15);
    EXPECT_LE(both.left[j].max, std::min(rob.left[j].max, web.left[j].max) + 1e-15);
  }
}

TEST(LegKinematics, ServoAngleOrderIsById) {
  LegAngles l{}, r{};
  for (int j = 0; j < 6; ++j) {
    l[j] = 0.1 * (j + 1);
    r[j] = -0.05 * (j + 1);
  }
  const auto s = to_servo_angles(l, r);
  for (int k = 0; k < 12; ++k) {
    const auto& info = leg_servo_table()[k];
    const double ik = (info.side == Foot::Left ? l : r)[static_cast<int>(info.joint)];
    EXPECT_DOUBLE_EQ(s[k], info.direction * ik) << info.name;
  }
}
