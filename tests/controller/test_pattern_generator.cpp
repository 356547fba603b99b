// The whole tick: command -> COM/ZMP/feet -> joint angles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <vector>

#include "darwin/controller/body_mass.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

using namespace darwin::controller;

namespace {

WalkingPatternGenerator make(const PatternGeneratorParams& p = {}) {
  auto r = WalkingPatternGenerator::create(p);
  EXPECT_TRUE(r) << r.error();
  return std::move(*r);
}

Eigen::Isometry3d foot_iso(const FootState& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(f.yaw, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = f.position;
  return T;
}

struct Stats {
  double zmp_err = 0;  // after the first second
  int ik_failures = 0;
  int ticks = 0;
  TickOutput last;
};

Stats run(WalkingPatternGenerator& g, const WalkCommand& cmd, double walk_time, double total,
          ZeroedVector2d u_s = {}) {
  Stats s;
  WalkCommand stop = cmd;
  stop.walk = false;
  const auto n = static_cast<int>(total / g.period() + 0.5);
  for (int k = 0; k < n; ++k) {
    TickInput in;
    in.command = k * g.period() < walk_time ? cmd : stop;
    in.u_s = u_s;
    const TickOutput o = g.tick(in);
    EXPECT_EQ(o.tick, k);
    if (o.status != TickStatus::Ok) ++s.ik_failures;
    if (o.time >= 1.0) s.zmp_err = std::max(s.zmp_err, (o.zmp_model - o.zmp_reference).norm());
    // Joint angles reproduce the planned feet relative to the torso.
    if (o.status == TickStatus::Ok) {
      const Eigen::Isometry3d inv = o.torso.inverse();
      const Eigen::Vector3d el = leg_forward_kinematics(Foot::Left, o.left_leg).translation() -
                      (inv * foot_iso(o.left_foot)).translation();
      const Eigen::Vector3d er = leg_forward_kinematics(Foot::Right, o.right_leg).translation() -
                      (inv * foot_iso(o.right_foot)).translation();
      EXPECT_LT(el.norm() + er.norm(), 1e-9) << "tick " << k;
    }
    EXPECT_GE(o.left_foot.position.z(), 0);
    EXPECT_GE(o.right_foot.position.z(), 0);
    // The COM is where the torso and the COM offset put it (the lumped model; Links: its own test).
    if (g.params().com_model == PatternGeneratorParams::ComModel::Lumped) {
      EXPECT_LT((o.torso * g.params().com_offset - o.com).norm(), 1e-12);
    }
    s.last = o;
    ++s.ticks;
  }
  return s;
}

}  // namespace

TEST(PatternGenerator, StandsStillWithoutACommand) {
  auto g = make();
  const auto s = run(g, {}, 0, 2.0);
  EXPECT_EQ(s.ik_failures, 0);
  EXPECT_EQ(s.last.phase, GaitPhase::Standing);
  EXPECT_NEAR(s.last.com.x(), 0, 1e-12);
  EXPECT_NEAR(s.last.com.y(), 0, 1e-12);
  EXPECT_NEAR(s.last.com.z(), g.params().preview.model.com_height, 1e-15);
  // Legs mirror each other, knees bent, feet flat.
  const auto& l = s.last.left_leg;
  const auto& r = s.last.right_leg;
  EXPECT_NEAR(l[0], -r[0], 1e-12);
  EXPECT_NEAR(l[1], -r[1], 1e-12);
  EXPECT_NEAR(l[3], r[3], 1e-12);
  EXPECT_GT(l[3], 0.5);
  EXPECT_NEAR(l[2] + l[3] + l[4], 0, 1e-12);
  // Servo angles follow the dir table: right knee positive, left knee negative.
  EXPECT_GT(s.last.servo_angles[13 - 7], 0.5);
  EXPECT_LT(s.last.servo_angles[14 - 7], -0.5);
  std::cout << format_gains(g.preview().gains());
}

TEST(PatternGenerator, WalksStraightAndStops) {
  auto g = make();
  const auto s = run(g, {0.15, 0, 0, true}, 5.0, 8.0);
  EXPECT_EQ(s.ik_failures, 0);
  EXPECT_LT(s.zmp_err, 0.01);
  const auto& o = s.last;
  EXPECT_EQ(o.phase, GaitPhase::Standing);
  // Feet side by side, COM back above their midpoint and at rest.
  EXPECT_NEAR(o.left_foot.position.x(), o.right_foot.position.x(), 1e-12);
  EXPECT_NEAR(o.left_foot.position.y() - o.right_foot.position.y(), 2 * g.params().planner.half_separation, 1e-12);
  EXPECT_NEAR(o.com.x(), (o.left_foot.position.x() + o.right_foot.position.x()) / 2, 1e-3);
  EXPECT_NEAR(o.com.y(), 0, 1e-3);
  EXPECT_LT(o.com_velocity.norm(), 1e-3);
  // It went roughly as far as commanded: 5 s at 0.15 m/s, less the start-up shift.
  EXPECT_GT(o.com.x(), 0.6);
  EXPECT_LT(o.com.x(), 0.8);
}

TEST(PatternGenerator, SwingFootLiftsAndStanceFootStays) {
  auto g = make();
  double max_lift = 0;
  Eigen::Vector3d stance_at_liftoff = Eigen::Vector3d::Zero();
  const FootState* stance = nullptr;
  GaitPhase prev = GaitPhase::Standing;
  for (int k = 0; k < 400; ++k) {
    const auto o = g.tick({{0.2, 0, 0, true}, {}});
    ASSERT_EQ(o.status, TickStatus::Ok) << "tick " << k;
    if (o.phase == GaitPhase::SingleSupport) {
      const bool left_stance = o.support == Support::Left;
      stance = left_stance ? &o.left_foot : &o.right_foot;
      const FootState& swing = left_stance ? o.right_foot : o.left_foot;
      if (prev != GaitPhase::SingleSupport) stance_at_liftoff = stance->position;
      EXPECT_LT((stance->position - stance_at_liftoff).norm(), 1e-15);
      EXPECT_NEAR(stance->position.z(), 0, 1e-15);
      max_lift = std::max(max_lift, swing.position.z());
    } else {
      EXPECT_NEAR(o.left_foot.position.z(), 0, 1e-15);
      EXPECT_NEAR(o.right_foot.position.z(), 0, 1e-15);
    }
    prev = o.phase;
  }
  EXPECT_NEAR(max_lift, g.params().swing.lift_height, 1e-3);
}

TEST(PatternGenerator, SidewaysTurningAndClampedCommandsStaySolvable) {
  // The last command saturates forward, lateral and turn limits at once; its ZMP excursions
  // (8 cm forward, 4 cm sideways and 20 deg per step) cost a little more tracking error.
  struct Case {
    WalkCommand cmd;
    double max_zmp_error;
  };
  for (const Case c : {Case{{0, 0.06, 0, true}, 0.01}, Case{{0, -0.06, 0, true}, 0.01},
                       Case{{0.1, 0, 0.5, true}, 0.01}, Case{{0.05, 0.03, -0.5, true}, 0.01},
                       Case{{-0.12, 0, 0, true}, 0.01}, Case{{2.0, 1.0, 3.0, true}, 0.015}}) {
    auto g = make();
    const auto s = run(g, c.cmd, 4.0, 6.0);
    const auto& cmd = c.cmd;
    EXPECT_EQ(s.ik_failures, 0) << cmd.vx << " " << cmd.vy << " " << cmd.yaw_rate;
    EXPECT_LT(s.zmp_err, c.max_zmp_error) << cmd.vx << " " << cmd.vy << " " << cmd.yaw_rate;
    EXPECT_EQ(s.last.phase, GaitPhase::Standing);
    std::cout << "command (" << cmd.vx << ", " << cmd.vy << ", " << cmd.yaw_rate
              << "): max |ZMP error| " << s.zmp_err * 1000 << " mm\n";
  }
}

TEST(PatternGenerator, ClampFlagsReachTheOutput) {
  auto g = make();
  const auto o = g.tick({{5.0, 0, 0, true}, {}});
  EXPECT_TRUE(o.command_status.forward_clamped);
  EXPECT_FALSE(o.command_status.lateral_clamped);
}

TEST(PatternGenerator, SupervisoryTermEntersTheComDynamics) {
  // Eq. 11: u = ... - u_s. A constant positive u_s.y pushes the COM towards -y relative to the
  // same walk without it (the integral action then pulls the ZMP back).
  auto a = make(), b = make();
  const WalkCommand cmd{0.1, 0, 0, true};
  double dy_min = 0;
  for (int k = 0; k < 30; ++k) {
    const auto oa = a.tick({cmd, {}});
    const auto ob = b.tick({cmd, {0.0, 5.0}});
    dy_min = std::min(dy_min, ob.com.y() - oa.com.y());
    EXPECT_DOUBLE_EQ(oa.com.x(), ob.com.x());
  }
  EXPECT_LT(dy_min, -1e-4);
}

TEST(PatternGenerator, TickInputDefaultsToZeroSupervisoryTerm) {
  TickInput a{};
  TickInput b{{0.1, 0, 0, true}, {}};
  EXPECT_EQ(a.u_s, Eigen::Vector2d::Zero());
  EXPECT_EQ(b.u_s, Eigen::Vector2d::Zero());
  b.u_s = Eigen::Vector2d(1.0, 2.0);
  EXPECT_EQ(b.u_s.y(), 2.0);
}

TEST(PatternGenerator, ResetRestartsAtAPose) {
  auto g = make();
  run(g, {0.2, 0, 0, true}, 1.0, 1.0);
  g.reset({1.0, 2.0, 0.5});
  EXPECT_EQ(g.next_tick(), 0);
  const auto o = g.tick({});
  EXPECT_NEAR(o.com.x(), 1.0, 1e-12);
  EXPECT_NEAR(o.com.y(), 2.0, 1e-12);
  EXPECT_EQ(o.status, TickStatus::Ok);
  const double yaw = Eigen::AngleAxisd(o.torso.linear()).angle();
  EXPECT_NEAR(yaw, 0.5, 1e-12);
}

// The link-by-link COM model, cross-checked against body_com(): every tick of a walk puts the mass
// model's COM of the pose it outputs (torso and leg angles, arms as given) on the planned COM. The
// lumped model, by the same check, is millimetres off: the legs' mass does not follow the torso.
TEST(PatternGeneratorComModel, LinksPutTheMassModelsComOnThePlanAndLumpedDoesNot) {
  WalkCommand cmd;
  cmd.walk = true;
  cmd.vx = 0.1;
  auto worst = [&](PatternGeneratorParams::ComModel model, double* residual) {
    PatternGeneratorParams p;
    p.com_model = model;
    p.upper_body[0] = -0.8, p.upper_body[1] = 0.8;  // shoulders back, as darwin-walk holds them
    auto g = make(p);
    double err = 0, res = 0;
    for (int k = 0; k < 600; ++k) {
      TickInput in;
      in.command = cmd;
      const TickOutput o = g.tick(in);
      EXPECT_EQ(o.status, TickStatus::Ok) << "tick " << k;
      const Eigen::Vector3d com = o.torso * body_com(p.body, with_legs(p.upper_body, o.servo_angles));
      const double e = (com.head<2>() - o.com.head<2>()).norm();
      if (model == PatternGeneratorParams::ComModel::Links) EXPECT_NEAR(o.com_model_residual, e, 1e-12) << "tick " << k;
      if (k > 0) err = std::max(err, e);  // tick 0 starts the iteration from the lumped placement
      res = std::max(res, o.com_model_residual);
    }
    *residual = res;
    return err;
  };
  double residual_links = 0, residual_lumped = 0;
  const double links = worst(PatternGeneratorParams::ComModel::Links, &residual_links);
  const double lumped = worst(PatternGeneratorParams::ComModel::Lumped, &residual_lumped);
  std::cout << "worst mass-model COM error over a 6 s walk: links " << links * 1e3 << " mm, lumped "
            << lumped * 1e3 << " mm\n";
  EXPECT_LT(links, 0.2e-3);
  EXPECT_LT(residual_links, 1e-3);  // tick 0 included
  EXPECT_EQ(residual_lumped, 0.0);
  EXPECT_GT(lumped, 5e-3);
}

TEST(PatternGeneratorZmpCorrection, SettingsAreChecked) {
  PatternGeneratorParams p;
  p.zmp_correction = PatternGeneratorParams::ZmpCorrection::Multibody;
  EXPECT_TRUE(WalkingPatternGenerator::create(p));
  p.com_model = PatternGeneratorParams::ComModel::Links;  // the correction is made for the lumped placement
  auto links = WalkingPatternGenerator::create(p);
  ASSERT_FALSE(links);
  EXPECT_NE(links.error().find("lumped"), std::string::npos) << links.error();
  p.com_model = PatternGeneratorParams::ComModel::Lumped;
  for (const double bad : {0.01, p.preview.horizon + 0.01, double(NAN)}) {
    p.multibody_horizon = bad;
    auto g = WalkingPatternGenerator::create(p);
    ASSERT_FALSE(g) << bad;
    EXPECT_NE(g.error().find("multibody_horizon"), std::string::npos) << g.error();
  }
  p.multibody_horizon = p.preview.horizon;
  EXPECT_TRUE(WalkingPatternGenerator::create(p));
}

// Standing still the correction is a constant from the first tick (reset() settles it): the static
// multibody ZMP is the mass model's COM (arms and head as held), so the plan's COM is moved by that
// COM's offset from the reference. (The mass model's COM then follows only ~75 % of the way: the legs
// stay with the feet.) Without the settling the torso would creep by that offset over the first
// seconds, away from the standing pose darwin-walk's start-up glides to.
TEST(PatternGeneratorZmpCorrection, StandingStillTheCorrectionIsConstantFromTheFirstTick) {
  PatternGeneratorParams plain, corrected;
  plain.upper_body[0] = -0.8, plain.upper_body[1] = 0.8;  // shoulders back, as darwin-walk holds them
  corrected = plain;
  corrected.zmp_correction = PatternGeneratorParams::ZmpCorrection::Multibody;
  auto a = make(plain), b = make(corrected);
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (int k = 0; k < 400; ++k) {
    const TickOutput oa = a.tick({}), ob = b.tick({});
    ASSERT_EQ(ob.status, TickStatus::Ok);
    const Eigen::Vector3d shift = ob.com - oa.com;
    if (k == 0) first = shift;
    EXPECT_LT((shift - first).norm(), 1e-6) << "tick " << k;
    if (k == 399) {
      const Eigen::Vector2d off =
          oa.zmp_reference - (oa.torso * body_com(plain.body, with_legs(plain.upper_body, oa.servo_angles))).head<2>();
      std::printf("standing: the mass model's COM is (%+.1f, %+.1f) mm from the reference, the correction (%+.1f, %+.1f) mm\n",
                  1e3 * off.x(), 1e3 * off.y(), 1e3 * shift.x(), 1e3 * shift.y());
      EXPECT_GT(off.norm(), 0.005);  // walk-ready arms: the plan's lumped COM is millimetres off
      EXPECT_LT((shift.head<2>() - off).norm(), 0.5e-3);
    }
  }
}

// A walk with the correction ends in the standing pose it began in: the legs after walking 3 s
// forward and stopping are the first tick's (the correction settles to the same constant wherever
// the robot stands).
TEST(PatternGeneratorZmpCorrection, AWalkEndsInTheStandingPoseItBeganIn) {
  PatternGeneratorParams p;
  p.upper_body[0] = -0.8, p.upper_body[1] = 0.8;
  p.zmp_correction = PatternGeneratorParams::ZmpCorrection::Multibody;
  auto g = make(p);
  const TickOutput first = make(p).tick({});  // an identical generator's first tick
  WalkCommand cmd;
  cmd.walk = true, cmd.vx = 0.05;
  const Stats s = run(g, cmd, 3.0, 8.0);
  ASSERT_EQ(s.ik_failures, 0);
  ASSERT_EQ(s.last.phase, GaitPhase::Standing);
  EXPECT_GT(s.last.torso.translation().x() - first.torso.translation().x(), 0.1) << "it walked";
  double worst = 0;
  for (int j = 0; j < kLegJointCount; ++j)
    worst = std::max({worst, std::abs(s.last.left_leg[j] - first.left_leg[j]), std::abs(s.last.right_leg[j] - first.right_leg[j])});
  EXPECT_LT(worst, 1e-4) << "rad: the legs stand as they did before the walk";
}

TEST(PatternGeneratorComModel, LinksSettingsAreChecked) {
  PatternGeneratorParams p;
  p.com_model = PatternGeneratorParams::ComModel::Links;
  p.com_iterations = 0;
  EXPECT_FALSE(WalkingPatternGenerator::create(p));
  p.com_iterations = 2;
  p.upper_body[3] = NAN;
  EXPECT_FALSE(WalkingPatternGenerator::create(p));
  p.upper_body[3] = 0;
  EXPECT_TRUE(WalkingPatternGenerator::create(p));
}
