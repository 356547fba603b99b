// ZMP reference (eq. 6 reading) and swing-foot trajectory boundary conditions.
#include <gtest/gtest.h>

#include <cmath>

#include "darwin/controller/swing_trajectory.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"
#include "darwin/controller/zmp_reference.hpp"

using namespace darwin::controller;

TEST(ZmpReference, SupportPointsShiftInwardByDelta) {
  ZmpReferenceParams p;
  p.inward_shift = 0.01;
  const Pose2D left{0.1, 0.042, 0}, right{0.0, -0.042, 0};
  const auto l = support_point(Support::Left, left, right, p);
  const auto r = support_point(Support::Right, left, right, p);
  const auto b = support_point(Support::Both, left, right, p);
  EXPECT_NEAR(l.y(), 0.032, 1e-15);   // epsilon = +1: -delta j
  EXPECT_NEAR(r.y(), -0.032, 1e-15);  // epsilon = -1: +delta j
  EXPECT_NEAR(l.x(), 0.1, 1e-15);
  EXPECT_NEAR(b.x(), 0.05, 1e-15);
  EXPECT_NEAR(b.y(), 0.0, 1e-15);
  // A yawed foot shifts along its own lateral axis.
  const Pose2D yawed{0, 0.042, std::numbers::pi / 2};
  const auto q = support_point(Support::Left, yawed, right, p);
  EXPECT_NEAR(q.x(), 0.01, 1e-15);
  EXPECT_NEAR(q.y(), 0.042, 1e-15);
  p.inward_shift = -0.011;  // outward: the sole box centre
  EXPECT_NEAR(support_point(Support::Left, left, right, p).y(), 0.053, 1e-15);
}

TEST(ZmpReference, FollowsTheGaitTimeline) {
  auto pl = *FootstepPlanner::create({});
  const auto& P = pl.params();
  ZmpReferenceParams zp;
  zp.inward_shift = 0.005;
  const double d = P.half_separation;
  EXPECT_NEAR(zmp_reference(pl.sample(0.0), zp).y(), 0.0, 1e-15);  // standing: midpoint
  pl.update(0.0, {0.2, 0, 0, true});
  const auto& s1 = pl.steps()[0];  // right swings, left stance
  const auto& s2 = pl.steps()[1];
  // Initial shift S_0: linear from the midpoint to the left stance point.
  EXPECT_NEAR(zmp_reference(pl.sample(0.0), zp).y(), 0.0, 1e-15);
  EXPECT_NEAR(zmp_reference(pl.sample(P.initial_shift_duration / 2), zp).y(), (d - 0.005) / 2, 1e-12);
  // Single support: constant at the stance foot.
  for (double t = s1.t_liftoff; t < s1.t_touchdown; t += 0.01) {
    const auto z = zmp_reference(pl.sample(t), zp);
    EXPECT_NEAR(z.y(), d - 0.005, 1e-12);
    EXPECT_NEAR(z.x(), 0.0, 1e-12);
  }
  // Double support: moves to the foot that just landed.
  const double tm = (s1.t_touchdown + s1.t_end) / 2;
  const auto zm = zmp_reference(pl.sample(tm), zp);
  EXPECT_NEAR(zm.y(), 0.0, 1e-12);
  EXPECT_NEAR(zm.x(), s1.to.x / 2, 1e-12);
  const auto z2 = zmp_reference(pl.sample(s2.t_liftoff + 0.01), zp);
  EXPECT_NEAR(z2.y(), -(d - 0.005), 1e-12);
  EXPECT_NEAR(z2.x(), s1.to.x, 1e-12);
  // Smooth transition: cubic blend, same ends.
  zp.transition = ZmpTransition::Smooth;
  const double tq = s1.t_touchdown + 0.25 * (s1.t_end - s1.t_touchdown);
  const double sq = 0.25 * 0.25 * (3 - 2 * 0.25);
  EXPECT_NEAR(zmp_reference(pl.sample(tq), zp).y(), (d - 0.005) + sq * (-2 * (d - 0.005)), 1e-12);
}

TEST(ZmpReference, SamplingMatchesPointwiseEvaluation) {
  auto pl = *FootstepPlanner::create({});
  pl.update(0.0, {0.15, 0.02, 0.2, true});
  std::vector<double> x(161), y(161);
  EXPECT_TRUE(sample_zmp_reference(pl, {}, 0.3, 0.01, x, y));
  for (std::size_t j = 0; j < x.size(); ++j) {
    const auto z = zmp_reference(pl.sample(0.3 + j * 0.01), {});
    EXPECT_DOUBLE_EQ(x[j], z.x());
    EXPECT_DOUBLE_EQ(y[j], z.y());
  }
  std::vector<double> lx(1000), ly(1000);
  EXPECT_FALSE(sample_zmp_reference(pl, {}, 0.0, 0.01, lx, ly));  // 10 s: beyond the plan
}

TEST(SwingFoot, BoundaryConditionsAndHeight) {
  SwingParams p;
  const Pose2D from{-0.06, -0.042, 0.0}, to{0.06, -0.05, 0.2};
  const double T = 0.24;
  const auto a = swing_foot(from, to, 0.0, T, p);
  const auto b = swing_foot(from, to, T, T, p);
  EXPECT_NEAR((a.position - Eigen::Vector3d(from.x, from.y, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((b.position - Eigen::Vector3d(to.x, to.y, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR(a.yaw, from.yaw, 1e-15);
  EXPECT_NEAR(b.yaw, to.yaw, 1e-15);
  EXPECT_NEAR(a.velocity.norm(), 0, 1e-15);  // at rest at lift-off
  EXPECT_NEAR(b.velocity.norm(), 0, 1e-15);  // and at touch-down
  EXPECT_NEAR(a.yaw_rate, 0, 1e-15);
  EXPECT_NEAR(b.yaw_rate, 0, 1e-15);
  EXPECT_NEAR(swing_foot(from, to, T / 2, T, p).position.z(), p.lift_height, 1e-15);
  // Whole medial part at Z_g; never below the ground nor above Z_g.
  double zmax = 0;
  for (int i = 0; i <= 2400; ++i) {
    const double t = T * i / 2400;
    const auto f = swing_foot(from, to, t, T, p);
    EXPECT_GE(f.position.z(), -1e-15);
    zmax = std::max(zmax, f.position.z());
    if (t >= p.alpha * T && t <= (1 - p.alpha) * T) {
      EXPECT_NEAR(f.position.z(), p.lift_height, 1e-12);
    }
  }
  EXPECT_NEAR(zmax, p.lift_height, 1e-15);
}

TEST(SwingFoot, VelocityIsTheDerivativeAndContinuous) {
  SwingParams p;
  p.alpha = 0.3;
  const Pose2D from{0.0, 0.042, -0.1}, to{0.08, 0.08, 0.25};
  const double T = 0.3, h = 1e-6;
  for (int i = 1; i < 300; ++i) {
    const double t = T * i / 300;
    const auto f = swing_foot(from, to, t, T, p);
    const auto fp = swing_foot(from, to, t + h, T, p), fm = swing_foot(from, to, t - h, T, p);
    const Eigen::Vector3d num = (fp.position - fm.position) / (2 * h);
    EXPECT_NEAR((num - f.velocity).norm(), 0, 1e-6) << "t = " << t;
    EXPECT_NEAR((fp.yaw - fm.yaw) / (2 * h), f.yaw_rate, 1e-6);
  }
  // Vertical velocity is zero where the phases meet (alpha T and (1 - alpha) T).
  EXPECT_NEAR(swing_foot(from, to, p.alpha * T, T, p).velocity.z(), 0, 1e-12);
  EXPECT_NEAR(swing_foot(from, to, (1 - p.alpha) * T, T, p).velocity.z(), 0, 1e-12);
}

TEST(SwingFoot, DoubleSupportIsGrounded) {
  const auto g = grounded({0.1, 0.2, 0.3});
  EXPECT_EQ(g.position, Eigen::Vector3d(0.1, 0.2, 0));
  EXPECT_EQ(g.velocity, Eigen::Vector3d::Zero());
  EXPECT_TRUE(validate(SwingParams{}).empty());
  EXPECT_FALSE(validate(SwingParams{0.03, 0.0}).empty());
  EXPECT_FALSE(validate(SwingParams{0.03, 0.6}).empty());
  EXPECT_FALSE(validate(SwingParams{-0.01, 0.25}).empty());
}

TEST(SwingFoot, LandingSpeedIsTheTouchDownVelocityAndTheDescentStaysMonotonic) {
  // darwin-walk's gait: Z_g 0.02 m, alpha 0.5, T_ss 0.4 s, landing at 0.1 m/s.
  SwingParams p{0.02, 0.5, 0.1};
  const Pose2D from{0.0, 0.042, 0.0}, to{0.05, 0.042, 0.0};
  const double T = 0.4, h = 1e-6;
  const auto land = swing_foot(from, to, T, T, p);
  EXPECT_NEAR(land.position.z(), 0, 1e-15);
  EXPECT_NEAR(land.velocity.z(), -0.1, 1e-12);
  // Lift-off and the top of the swing are unchanged; velocity is the derivative throughout.
  EXPECT_NEAR(swing_foot(from, to, 0.0, T, p).velocity.norm(), 0, 1e-15);
  EXPECT_NEAR(swing_foot(from, to, T / 2, T, p).position.z(), 0.02, 1e-15);
  double z_prev = 0.02;
  for (int i = 1; i < 400; ++i) {
    const double t = T * i / 400;
    const auto f = swing_foot(from, to, t, T, p);
    EXPECT_NEAR((swing_foot(from, to, t + h, T, p).position.z() - swing_foot(from, to, t - h, T, p).position.z()) / (2 * h),
                f.velocity.z(), 1e-6) << "t = " << t;
    if (t > T / 2) {
      EXPECT_LE(f.position.z(), z_prev + 1e-15) << "rises again at t = " << t;
      EXPECT_GE(f.position.z(), 0);
    }
    if (t > T / 2) z_prev = f.position.z();
  }
  // Why: 20 ms before touch-down the foot is ~2 mm up instead of 0.17 mm, so a millimetre of height
  // or tilt error moves the touch-down by ~10 ms instead of ~50 ms.
  EXPECT_GT(swing_foot(from, to, T - 0.02, T, p).position.z(), 0.0019);
  EXPECT_LT(swing_foot(from, to, T - 0.02, T, SwingParams{0.02, 0.5, 0.0}).position.z(), 0.0002);
}

TEST(SwingFoot, LandingSpeedLimits) {
  EXPECT_FALSE(validate(SwingParams{0.02, 0.5, -0.1}).empty());
  EXPECT_FALSE(validate(SwingParams{0.02, 0.5, 1.5}).empty());
  // 2.5 Z_g / (alpha T_ss) = 0.25 m/s for the darwin-walk gait: at the limit the descent is still monotonic.
  EXPECT_TRUE(validate_descent(SwingParams{0.02, 0.5, 0.25}, 0.4).empty());
  EXPECT_FALSE(validate_descent(SwingParams{0.02, 0.5, 0.26}, 0.4).empty());
  const SwingParams edge{0.02, 0.5, 0.25};
  double z_prev = 0.02;
  for (int i = 0; i <= 200; ++i) {
    const double z = swing_foot({}, {0.05, 0, 0}, 0.2 + 0.2 * i / 200, 0.4, edge).position.z();
    EXPECT_LE(z, z_prev + 1e-12);
    z_prev = z;
  }
  PatternGeneratorParams g;  // core defaults: alpha 0.25, T_ss 0.25 s; with Z_g 5 mm the limit is 0.2 m/s
  g.swing.lift_height = 0.005;
  g.swing.landing_speed = 0.5;
  const auto refused = WalkingPatternGenerator::create(g);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("landing_speed"), std::string::npos) << refused.error();
}
