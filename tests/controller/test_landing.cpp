// The leg-goal corrections behind landing on time: the servo velocity lead (servo_lag.hpp) and the
// swing foot re-targeted from the measured legs (swing_feedback.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "darwin/controller/compliance.hpp"
#include "darwin/controller/servo_lag.hpp"
#include "darwin/controller/swing_feedback.hpp"

using namespace darwin::controller;

namespace {

constexpr int kAnklePitch = static_cast<int>(LegJoint::AnklePitch), kAnkleRoll = static_cast<int>(LegJoint::AnkleRoll);

TickOutput tick_with(std::int64_t k, const LegAngles& left, const LegAngles& right) {
  TickOutput o;
  o.tick = k;
  o.left_leg = left, o.right_leg = right;
  return o;
}

// A walking tick in single support on the right foot: left swing foot 1 cm up and 2 cm ahead.
TickOutput single_support_right() {
  auto g = WalkingPatternGenerator::create({});
  EXPECT_TRUE(g) << g.error();
  WalkCommand walk;
  walk.vx = 0.1;
  walk.walk = true;
  for (int k = 0; k < 1000; ++k) {
    const TickOutput o = g->tick({walk});
    if (o.phase == GaitPhase::SingleSupport && o.support == Support::Right && o.left_foot.position.z() > 0.02) return o;
  }
  ADD_FAILURE() << "no single support on the right foot";
  return {};
}

Eigen::Vector3d sole_normal_in(const Eigen::Isometry3d& frame, Foot side, const LegAngles& q) {
  return frame.linear().transpose() * leg_forward_kinematics(side, q).linear().col(2);
}

}  // namespace

TEST(ServoLag, Mx28TimeConstant) {
  // 2 pi / (P w0): 17.0 ms at P = 64 and the data sheet's 55 rpm.
  EXPECT_NEAR(mx28_velocity_lag(64, 55 * 2 * std::numbers::pi / 60), 0.01705, 1e-5);
}

TEST(ServoLag, LeadsARampByTauTimesItsRateAfterTwoTicks) {
  ServoLagParams p;
  p.gain = 1.0;
  p.time_constant = {0.01, 0.02, 0.03, 0.017, 0.017, 0.017};
  ServoLagCompensator c(p);
  const double T = 0.01;
  for (int k = 0; k < 5; ++k) {
    LegAngles l{}, r{};
    l[3] = 0.5 + 4.0 * k * T;               // knee at 4 rad/s
    r[2] = 0.1 - 2.0 * k * T + 30 * std::pow(k * T, 2);  // a parabola: exact from three points
    const LegOffsets o = c.update(tick_with(k, l, r), T);
    if (k < 2) {
      EXPECT_EQ(o.left[3], 0.0) << "no rate before three ticks";
      continue;
    }
    EXPECT_NEAR(o.left[3], 0.017 * 4.0, 1e-12);
    EXPECT_NEAR(o.right[2], 0.03 * (-2.0 + 60 * k * T), 1e-9);
    EXPECT_EQ(o.left[0], 0.0);
  }
  // A gap in the ticks restarts the history; reset() too.
  EXPECT_EQ(c.update(tick_with(9, {}, {}), T).left[3], 0.0);
  c.reset();
  EXPECT_EQ(c.update(tick_with(10, {}, {}), T).left[3], 0.0);
}

TEST(ServoLag, GainZeroClampAndValidation) {
  ServoLagParams p;
  p.time_constant.fill(0.017);
  ServoLagCompensator off(p);  // gain 0
  p.gain = 1.0;
  p.max_offset = 0.05;
  ServoLagCompensator clamped(p);
  for (int k = 0; k < 3; ++k) {
    LegAngles l{};
    l[3] = 10.0 * k * 0.01;  // 10 rad/s: 0.17 rad of lead
    EXPECT_EQ(off.update(tick_with(k, l, {}), 0.01).left[3], 0.0);
    const double lead = clamped.update(tick_with(k, l, {}), 0.01).left[3];
    if (k == 2) EXPECT_NEAR(lead, 0.05, 1e-15);
  }
  EXPECT_TRUE(validate(p).empty());
  p.gain = -1;
  EXPECT_FALSE(validate(p).empty());
  p.gain = 1, p.time_constant[2] = NAN;
  EXPECT_FALSE(validate(p).empty());
}

TEST(SwingFeedback, MeasuredAsPlannedChangesNothing) {
  const TickOutput o = single_support_right();
  SwingFootFeedback f({1.0, 1.0});
  const LegTargets t = f.update(o, o.left_leg, o.right_leg);
  EXPECT_EQ(f.weight(Foot::Left), 1.0);
  EXPECT_EQ(f.weight(Foot::Right), 0.0);
  for (int j = 0; j < kLegJointCount; ++j) {
    EXPECT_NEAR(t.left[j], o.left_leg[j], 1e-9) << j;
    EXPECT_EQ(t.right[j], o.right_leg[j]) << "the stance leg is never re-targeted";
  }
}

TEST(SwingFeedback, SwingSoleFollowsTheMeasuredStanceSole) {
  // The stance leg gives: hip roll 0.05 rad and knee 0.03 rad off the plan (the trunk rolls and sinks
  // over the stance foot). Placement puts the swing sole where the plan has it relative to the stance sole.
  const TickOutput o = single_support_right();
  LegAngles stance = o.right_leg;
  stance[static_cast<int>(LegJoint::HipRoll)] += 0.05;
  stance[static_cast<int>(LegJoint::Knee)] += 0.03;
  SwingFootFeedback f({1.0, 0.0});
  const LegTargets t = f.update(o, o.left_leg, stance);
  const Eigen::Isometry3d planned = leg_forward_kinematics(Foot::Right, o.right_leg).inverse() * leg_forward_kinematics(Foot::Left, o.left_leg);
  const Eigen::Isometry3d placed = leg_forward_kinematics(Foot::Right, stance).inverse() * leg_forward_kinematics(Foot::Left, t.left);
  EXPECT_LT((placed.translation() - planned.translation()).norm(), 1e-9);
  EXPECT_LT((placed.linear() - planned.linear()).norm(), 1e-9);
  // Without it the swing sole would be off by millimetres.
  const Eigen::Isometry3d uncorrected = leg_forward_kinematics(Foot::Right, stance).inverse() * leg_forward_kinematics(Foot::Left, o.left_leg);
  EXPECT_GT((uncorrected.translation() - planned.translation()).norm(), 0.005);
}

TEST(SwingFeedback, AnkleLevelsTheSoleForTheMeasuredHipAndKnee) {
  // The swing hip pitch lags by 0.04 rad and the knee by -0.03 rad (the fast knee extension before
  // touch-down); hip roll 0.02. With the ankle solved from the measured shank, the sole normal the
  // measured hip/knee and the commanded ankle give is the planned one.
  const TickOutput o = single_support_right();
  LegAngles swing = o.left_leg;
  swing[static_cast<int>(LegJoint::HipPitch)] += 0.04;
  swing[static_cast<int>(LegJoint::Knee)] -= 0.03;
  swing[static_cast<int>(LegJoint::HipRoll)] += 0.02;
  SwingFootFeedback f({0.0, 1.0});
  const LegTargets t = f.update(o, swing, o.right_leg);
  LegAngles result = swing;  // hip and knee where they are, ankle as commanded
  result[kAnklePitch] = t.left[kAnklePitch], result[kAnkleRoll] = t.left[kAnkleRoll];
  const Eigen::Vector3d want = leg_forward_kinematics(Foot::Left, o.left_leg).linear().col(2);
  EXPECT_LT((leg_forward_kinematics(Foot::Left, result).linear().col(2) - want).norm(), 1e-9);
  EXPECT_GT((leg_forward_kinematics(Foot::Left, swing).linear().col(2) - want).norm(), 0.02) << "the error was real";
  for (int j = 0; j < kAnklePitch; ++j) EXPECT_EQ(t.left[j], o.left_leg[j]) << "leveling moves the ankle only";
}

TEST(SwingFeedback, WeightsFadeWithTheLoadShare) {
  SwingFootFeedback f({1.0, 1.0});
  TickOutput o;
  o.left_foot.position = {0.0, 0.042, 0}, o.right_foot.position = {0.05, -0.042, 0};
  // Standing, ZMP midway: no correction.
  o.phase = GaitPhase::Standing;
  o.zmp_model = {0.025, 0.0};
  f.update(o, o.left_leg, o.right_leg);
  EXPECT_NEAR(f.weight(Foot::Left), 0.0, 1e-12);
  EXPECT_NEAR(f.weight(Foot::Right), 0.0, 1e-12);
  // Start shift towards the right foot, 3/4 of the way: the left (first swing) foot fades in from 0.
  o.phase = GaitPhase::DoubleSupport, o.support = Support::Right;
  o.zmp_model = {0.0375, -0.021};
  f.update(o, o.left_leg, o.right_leg);
  EXPECT_NEAR(f.weight(Foot::Left), 0.5, 1e-12);
  EXPECT_NEAR(f.weight(Foot::Right), 0.0, 1e-12);
  // Single support: swing 1, stance 0.
  o.phase = GaitPhase::SingleSupport;
  f.update(o, o.left_leg, o.right_leg);
  EXPECT_EQ(f.weight(Foot::Left), 1.0);
  EXPECT_EQ(f.weight(Foot::Right), 0.0);
  // The double support after that step, ZMP 1/4 of the way to the landed left foot: 1 - load share.
  o.phase = GaitPhase::DoubleSupport, o.support = Support::Left;
  o.zmp_model = {0.0375, -0.021};
  f.update(o, o.left_leg, o.right_leg);
  EXPECT_NEAR(f.weight(Foot::Left), 0.75, 1e-12);
  EXPECT_NEAR(f.weight(Foot::Right), 0.25, 1e-12);
  EXPECT_NEAR(left_load_share(o), 0.25, 1e-12);
  // Stop shift back to the midpoint: fades to 0 there.
  o.support = Support::Both;
  o.zmp_model = {0.025, 0.0};
  f.update(o, o.left_leg, o.right_leg);
  EXPECT_NEAR(f.weight(Foot::Left), 0.0, 1e-12);
  EXPECT_NEAR(f.weight(Foot::Right), 0.0, 1e-12);
  EXPECT_TRUE(validate(SwingFeedbackParams{1.0, 0.5}).empty());
  EXPECT_FALSE(validate(SwingFeedbackParams{1.5, 0.5}).empty());
  EXPECT_FALSE(validate(SwingFeedbackParams{1.0, -0.1}).empty());
}

// The tilt correction cross-checked against geometry: tip the whole robot (torso and stance sole
// together, the stance leg as planned) about the stance sole's toe or side edge by a known rotation;
// the corrected swing sole, carried through that tipped torso into the world, lands where the plan
// puts it (flat, same place). Without tilt it would be carried off with the robot.
TEST(SwingFeedback, TiltPlacesTheSwingSoleWhereThePlanHasItInTheWorld) {
  const TickOutput o = single_support_right();  // left foot swinging, right stance
  SwingFeedbackParams p{1.0, 0.0, 1.0};
  SwingFootFeedback f(p);
  const Eigen::Isometry3d stance_in_torso = leg_forward_kinematics(Foot::Right, o.right_leg);
  const Eigen::Isometry3d swing_in_torso = leg_forward_kinematics(Foot::Left, o.left_leg);
  // The plan's world: the stance sole at the origin, flat.
  const Eigen::Isometry3d world_torso_planned = stance_in_torso.inverse();
  const Eigen::Isometry3d world_swing_planned = world_torso_planned * swing_in_torso;
  struct Case {
    double roll, pitch;
    Eigen::Vector3d pivot;  // in the stance (right) sole frame
  };
  for (const Case& c : {Case{0.0, 0.35, {p.sole_front, 0, 0}},          // nose down 20 deg: about the toe
                        Case{0.0, -0.2, {-p.sole_back, 0, 0}},          // back: about the heel
                        Case{0.2, 0.0, {0, -p.sole_outer, 0}},          // right side down: the right sole's outer edge
                        Case{-0.15, 0.0, {0, p.sole_inner, 0}}}) {      // left side down: its inner edge
    TrunkTilt tilt{c.roll, c.pitch};
    const Eigen::Matrix3d e = (Eigen::AngleAxisd(c.pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(c.roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
    // The robot tipped about the pivot: the torso's orientation error is e (torso frame).
    const Eigen::Matrix3d sole_rot = stance_in_torso.linear().transpose() * e * stance_in_torso.linear();
    Eigen::Isometry3d about_pivot = Eigen::Isometry3d::Identity();
    about_pivot.linear() = sole_rot;
    about_pivot.translation() = c.pivot - sole_rot * c.pivot;
    const Eigen::Isometry3d world_torso_tipped = about_pivot * world_torso_planned;
    ASSERT_LT((world_torso_tipped.linear() - world_torso_planned.linear() * e).norm(), 1e-9) << "the torso tipped by e";
    const LegTargets t = f.update(o, o.left_leg, o.right_leg, &tilt);
    const Eigen::Isometry3d world_swing = world_torso_tipped * leg_forward_kinematics(Foot::Left, t.left);
    EXPECT_LT((world_swing.translation() - world_swing_planned.translation()).norm(), 1e-6)
        << "roll " << c.roll << " pitch " << c.pitch;
    EXPECT_LT((world_swing.linear() - world_swing_planned.linear()).norm(), 1e-6) << "the sole stays level";
    // Without the tilt the foot goes with the robot: far off.
    const LegTargets untilted = f.update(o, o.left_leg, o.right_leg);
    const Eigen::Isometry3d carried = world_torso_tipped * leg_forward_kinematics(Foot::Left, untilted.left);
    EXPECT_GT((carried.translation() - world_swing_planned.translation()).norm(), 0.005);
    EXPECT_EQ(t.right, o.right_leg) << "the stance leg is never re-targeted";
  }
  // tilt 0 ignores the tilt.
  SwingFootFeedback no_tilt({1.0, 0.0, 0.0});
  TrunkTilt tilt{0.1, 0.2};
  const LegTargets a = no_tilt.update(o, o.left_leg, o.right_leg, &tilt), b = no_tilt.update(o, o.left_leg, o.right_leg);
  EXPECT_EQ(a.left, b.left);
}
