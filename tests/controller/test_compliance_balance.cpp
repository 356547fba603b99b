// Servo compliance compensation and IMU balance feedback (core/compliance.hpp, core/balance.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "darwin/controller/balance.hpp"
#include "darwin/controller/compliance.hpp"

using namespace darwin::controller;

namespace {

TickOutput standing_output() {
  auto g = WalkingPatternGenerator::create({});
  EXPECT_TRUE(g) << g.error();
  return g->tick({});
}

constexpr int kRoll = static_cast<int>(LegJoint::HipRoll);
constexpr int kKnee = static_cast<int>(LegJoint::Knee);

}  // namespace

TEST(Compliance, Mx28Stiffness) {
  EXPECT_NEAR(mx28_stiffness(32, 2.5), 12.73, 0.01);  // sim/ode README: 12.7 N m/rad at P = 32
  EXPECT_NEAR(mx28_stiffness(64, 2.5), 25.46, 0.01);
}

TEST(Compliance, StandingIsSymmetricAndUnloadsTheKnees) {
  const TickOutput o = standing_output();
  const ComplianceParams p;
  const ComplianceOffsets c = compliance_offsets(o, LegGeometry{}, p);
  EXPECT_NEAR(c.load_left, 0.5, 1e-9);
  // Half the weight on each knee, knee ahead of the ankle: the knee must extend (negative torque),
  // so its goal is less flexed than the plan.
  EXPECT_LT(c.torque_left[kKnee], -0.3);
  EXPECT_NEAR(c.torque_left[kKnee], c.torque_right[kKnee], 1e-9);
  EXPECT_NEAR(c.left[kKnee], c.torque_left[kKnee] / p.stiffness[kKnee], 1e-12);
  // Mirror symmetry: roll torques opposite, pitch-axis torques equal.
  EXPECT_NEAR(c.torque_left[kRoll], -c.torque_right[kRoll], 1e-9);
}

TEST(Compliance, SingleSupportLoadsTheStanceLeg) {
  TickOutput o = standing_output();
  o.phase = GaitPhase::SingleSupport;
  o.support = Support::Right;
  // COM over the right foot (torso moved right), left foot lifted.
  o.zmp_model = o.right_foot.position.head<2>();
  o.torso.translation().y() = o.right_foot.position.y();
  o.left_foot.position.z() = 0.02;
  const ComplianceOffsets c = compliance_offsets(o, LegGeometry{}, ComplianceParams{});
  EXPECT_EQ(c.load_left, 0.0);
  // The torso hangs inward of the right hip: the right hip roll pushes the leg the negative way
  // about x (holds the pelvis up on the swing side), about 1 N m.
  EXPECT_LT(c.torque_right[kRoll], -0.6);
  EXPECT_GT(c.torque_right[kRoll], -1.5);
  // The swing leg only carries itself: much smaller torques.
  for (int j = 0; j < kLegJointCount; ++j) EXPECT_LT(std::abs(c.torque_left[j]), 0.4) << j;
}

TEST(Compliance, GainZeroIsIdentityAndOffsetsAreClamped) {
  const TickOutput o = standing_output();
  ComplianceParams p;
  p.gain = 0;
  const auto servo = compensated_servo_angles(o, compliance_offsets(o, LegGeometry{}, p));
  for (int i = 0; i < 12; ++i) EXPECT_EQ(servo[i], o.servo_angles[i]);
  p.gain = 1;
  p.max_offset = 0.01;
  const ComplianceOffsets c = compliance_offsets(o, LegGeometry{}, p);
  for (int j = 0; j < kLegJointCount; ++j) EXPECT_LE(std::abs(c.left[j]), 0.01 + 1e-15);
}

TEST(Compliance, Validate) {
  EXPECT_TRUE(validate(ComplianceParams{}).empty());
  ComplianceParams p;
  p.stiffness[3] = 0;
  EXPECT_FALSE(validate(p).empty());
  p = {};
  p.leg_mass = {1, 1, 1, 1};
  EXPECT_FALSE(validate(p).empty());
}

TEST(Balance, OffsetsOpposeTheMotionAndAreClamped) {
  BalanceParams p;
  p.hip_roll = {0.5, 0.1};
  p.ankle_pitch = {0.0, 0.2};
  p.max_offset = 0.05;
  TrunkAttitude a;
  a.roll = 0.02, a.roll_rate = 0.1, a.pitch_rate = -0.1;
  const BalanceOffsets o = balance_offsets(a, p);
  EXPECT_NEAR(o.left[kRoll], 0.5 * 0.02 + 0.1 * 0.1, 1e-12);
  EXPECT_NEAR(o.right[kRoll], o.left[kRoll], 1e-12);
  EXPECT_NEAR(o.left[static_cast<int>(LegJoint::AnklePitch)], -0.02, 1e-12);
  EXPECT_EQ(o.left[kKnee], 0.0);
  a.roll_rate = 10;
  EXPECT_NEAR(balance_offsets(a, p).left[kRoll], 0.05, 1e-12);
  // Stance-only weighting puts the roll terms on the loaded leg.
  p.stance_only = true;
  const BalanceOffsets s = balance_offsets(a, p, 1.0);
  EXPECT_NEAR(s.left[kRoll], 0.05, 1e-12);
  EXPECT_EQ(s.right[kRoll], 0.0);
  EXPECT_TRUE(validate(p).empty());
  p.knee.rate = NAN;
  EXPECT_FALSE(validate(p).empty());
}

TEST(Balance, PlannedPitchIsNotAnError) {
  BalanceParams p;
  p.ankle_pitch = {1.0, 0.0};
  TrunkAttitude a;
  a.pitch = a.planned_pitch = 0.1;
  EXPECT_EQ(balance_offsets(a, p).left[static_cast<int>(LegJoint::AnklePitch)], 0.0);
}

TEST(Balance, SwingHipRollRollsTheSwingLegBackByTheTrunkRollError) {
  BalanceParams p;
  p.swing_hip_roll = {1.0, 0.0};
  TrunkAttitude a;
  a.roll = 0.05;  // trunk rolled right (left side up): towards a right swing leg
  // Left stance (load 1 on the left): only the right (swing) hip roll moves, by -error.
  const BalanceOffsets o = balance_offsets(a, p, 1.0);
  EXPECT_NEAR(o.right[kRoll], -0.05, 1e-12);
  EXPECT_EQ(o.left[kRoll], 0.0);
  EXPECT_EQ(o.right[static_cast<int>(LegJoint::AnkleRoll)], 0.0);
  // Split weight: half the correction on each leg.
  EXPECT_NEAR(balance_offsets(a, p, 0.5).left[kRoll], -0.025, 1e-12);
  // Clamped like every other term.
  p.max_offset = 0.01;
  EXPECT_NEAR(balance_offsets(a, p, 1.0).right[kRoll], -0.01, 1e-12);
  p.swing_hip_roll.rate = INFINITY;
  EXPECT_FALSE(validate(p).empty());
}
