// Parameters are validated at construction, with a message.
#include <gtest/gtest.h>

#include "darwin/controller/lipm.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

using namespace darwin::controller;

namespace {
bool mentions(const std::string& msg, const char* word) { return msg.find(word) != std::string::npos; }
}  // namespace

TEST(Contracts, CartTable) {
  auto neg = CartTableModel::create({-0.2, 0.01, 9.81});
  ASSERT_FALSE(neg);
  EXPECT_TRUE(mentions(neg.error(), "z_c")) << neg.error();
  auto zero_t = CartTableModel::create({0.2, 0.0, 9.81});
  ASSERT_FALSE(zero_t);
  EXPECT_TRUE(mentions(zero_t.error(), "period")) << zero_t.error();
  EXPECT_FALSE(CartTableModel::create({0.2, 0.01, 0.0}));
  EXPECT_FALSE(CartTableModel::create({std::nan(""), 0.01, 9.81}));
}

TEST(Contracts, Preview) {
  PreviewParams p;
  p.horizon = 0;
  auto h0 = PreviewController::create(p);
  ASSERT_FALSE(h0);
  EXPECT_TRUE(mentions(h0.error(), "horizon")) << h0.error();
  p.horizon = 0.004;  // shorter than T: N would be 0
  auto hs = PreviewController::create(p);
  ASSERT_FALSE(hs);
  EXPECT_TRUE(mentions(hs.error(), "N would be 0")) << hs.error();
  p = {};
  p.model.com_height = -0.25;
  auto zc = PreviewController::create(p);
  ASSERT_FALSE(zc);
  EXPECT_TRUE(mentions(zc.error(), "z_c")) << zc.error();
  p = {};
  p.model.period = 0;
  EXPECT_FALSE(PreviewController::create(p));
  p = {};
  p.r_input = 0;
  EXPECT_FALSE(PreviewController::create(p));
  p = {};
  p.q_error = -1;
  EXPECT_FALSE(PreviewController::create(p));
}

TEST(Contracts, LipmPlannerLeg) {
  EXPECT_FALSE(LipmAnalytic::create(-0.1));
  FootstepPlannerParams fp;
  fp.timing.single_support = 0;
  auto r = FootstepPlanner::create(fp);
  ASSERT_FALSE(r);
  EXPECT_TRUE(mentions(r.error(), "single_support")) << r.error();
  fp = {};
  fp.half_separation = -0.04;
  EXPECT_FALSE(FootstepPlanner::create(fp));
  fp = {};
  fp.limits.max_forward = -1;
  EXPECT_FALSE(FootstepPlanner::create(fp));
  LegGeometry lg;
  lg.thigh = 0;
  EXPECT_FALSE(validate(lg).empty());
}

TEST(Contracts, PatternGeneratorRejectsUnreachableConfigurations) {
  PatternGeneratorParams p;
  p.planner.limits.max_forward = 0.3;  // a 30 cm step at this crouch
  auto big = WalkingPatternGenerator::create(p);
  ASSERT_FALSE(big);
  EXPECT_TRUE(mentions(big.error(), "max_forward")) << big.error();
  EXPECT_TRUE(mentions(big.error(), "unreachable")) << big.error();

  p = {};
  p.preview.model.com_height = 0.25;  // with the model's COM offset the hip would be 0.25 m up
  auto tall = WalkingPatternGenerator::create(p);
  ASSERT_FALSE(tall);
  EXPECT_TRUE(mentions(tall.error(), "standing unreachable")) << tall.error();

  p = {};
  p.planner.limits.max_turn = 1.5;  // hip yaw limit
  auto turn = WalkingPatternGenerator::create(p);
  ASSERT_FALSE(turn);
  EXPECT_TRUE(mentions(turn.error(), "max_turn")) << turn.error();

  p = {};
  p.swing.lift_height = 0.09;  // knee would have to bend past its limit
  EXPECT_FALSE(WalkingPatternGenerator::create(p));

  p = {};
  p.preview.horizon = 0;
  EXPECT_FALSE(WalkingPatternGenerator::create(p));

  EXPECT_TRUE(WalkingPatternGenerator::create({}));
}
