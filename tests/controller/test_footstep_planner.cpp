// Footstep planner geometry: straight, sideways, turning, clamping, stop, replanning.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "darwin/controller/footstep_planner.hpp"

using namespace darwin::controller;

namespace {

FootstepPlanner make(const FootstepPlannerParams& p = {}) {
  auto r = FootstepPlanner::create(p);
  EXPECT_TRUE(r) << r.error();
  return *r;
}

// Common invariants of any plan: alternation, contiguous timing, feet at W (+) (0, +-d).
void check_plan(const FootstepPlanner& pl) {
  const auto& P = pl.params();
  const auto& st = pl.steps();
  for (std::size_t i = 0; i < st.size(); ++i) {
    const auto& s = st[i];
    EXPECT_NEAR(s.t_touchdown - s.t_liftoff, P.timing.single_support, 1e-12);
    EXPECT_NEAR(s.t_end - s.t_touchdown,
                s.closing ? P.final_shift_duration : P.timing.double_support, 1e-12);
    const Pose2D nominal = s.walk_frame.compose({0, side_sign(s.swing) * P.half_separation, 0});
    EXPECT_NEAR(s.to.x, nominal.x, 1e-12);
    EXPECT_NEAR(s.to.y, nominal.y, 1e-12);
    EXPECT_NEAR(wrap_angle(s.to.yaw - nominal.yaw), 0, 1e-12);
    // The landing foot is never on the wrong side of (or closer than 2d to) the stance foot,
    // measured across the stance foot's lateral axis.
    const Pose2D rel = s.stance.relative(s.to);
    EXPECT_GE(side_sign(s.swing) * rel.y, 2 * P.half_separation * std::cos(rel.yaw) - 1e-9)
        << "step " << s.index;
    if (i > 0 && !s.first) {
      const auto& p = st[i - 1];
      EXPECT_EQ(s.swing, other(p.swing));
      EXPECT_DOUBLE_EQ(s.t_liftoff, p.t_end);
      EXPECT_EQ(s.index, p.index + 1);
      // The new stance foot is where the previous swing foot landed.
      EXPECT_DOUBLE_EQ(s.stance.x, p.to.x);
      EXPECT_DOUBLE_EQ(s.from.x, p.stance.x);
    }
  }
}

}  // namespace

TEST(FootstepPlanner, StraightWalk) {
  auto pl = make();
  const auto& P = pl.params();
  const double Ts = P.timing.period(), d = P.half_separation;
  pl.update(0.0, {0.2, 0, 0, true});
  const auto& st = pl.steps();
  ASSERT_GE(st.size(), 5u);
  EXPECT_TRUE(st[0].first);
  EXPECT_EQ(st[0].swing, Foot::Right);  // paper: right foot first when not moving left
  EXPECT_DOUBLE_EQ(st[0].t_liftoff, P.initial_shift_duration);
  EXPECT_GE(st.back().t_end, P.plan_ahead);
  check_plan(pl);
  for (std::size_t i = 0; i < st.size(); ++i) {
    const auto& s = st[i];
    // Step length: each landing is 0.2 * Ts ahead of the other foot, side by side at 2d.
    const Pose2D rel = s.stance.relative(s.to);
    EXPECT_NEAR(rel.x, 0.2 * Ts, 1e-12);
    EXPECT_NEAR(std::abs(rel.y), 2 * d, 1e-12);
    EXPECT_NEAR(s.to.yaw, 0, 1e-15);
    EXPECT_NEAR(s.to.x, (i + 1) * 0.2 * Ts, 1e-12);
    EXPECT_NEAR(s.c.length, 0.2 * Ts, 1e-12);
    EXPECT_NEAR(s.c.direction, 0, 1e-12);
    EXPECT_FALSE(s.status.any());
  }
}

TEST(FootstepPlanner, SidewaysWalkLeadsWithTheOuterFoot) {
  auto pl = make();
  const auto& P = pl.params();
  const double Ts = P.timing.period(), d = P.half_separation, vy = 0.05;
  pl.update(0.0, {0, vy, 0, true});
  check_plan(pl);
  const auto& st = pl.steps();
  ASSERT_GE(st.size(), 5u);
  EXPECT_EQ(st[0].swing, Foot::Left);
  for (const auto& s : st) {
    const Pose2D rel = s.stance.relative(s.to);
    EXPECT_NEAR(rel.x, 0, 1e-12);
    if (s.swing == Foot::Left)
      EXPECT_NEAR(rel.y, 2 * d + 2 * vy * Ts, 1e-12);  // opens outward
    else
      EXPECT_NEAR(rel.y, -2 * d, 1e-12);  // closes back to the nominal separation
  }
  // Average speed matches the command over whole strides.
  const auto& last = st[st.size() - (st.size() % 2 == 0 ? 1 : 2)];
  const double walked = last.walk_frame.y, time = last.t_end - st[0].t_liftoff;
  EXPECT_NEAR(walked / (time / Ts), vy * Ts, 1e-9);
}

TEST(FootstepPlanner, TurningWalk) {
  auto pl = make();
  const auto& P = pl.params();
  const double Ts = P.timing.period(), w = 0.5, vx = 0.1;
  pl.update(0.0, {vx, 0, w, true});
  check_plan(pl);
  const auto& st = pl.steps();
  ASSERT_GE(st.size(), 5u);
  EXPECT_EQ(st[0].swing, Foot::Left);  // turning left: left foot opens first
  double heading = 0;
  for (const auto& s : st) {
    if (s.swing == Foot::Left) heading += 2 * w * Ts;
    EXPECT_NEAR(wrap_angle(s.walk_frame.yaw - heading), 0, 1e-12);
    EXPECT_NEAR(wrap_angle(s.to.yaw - heading), 0, 1e-12);
    const Pose2D rel = s.stance.relative(s.to);
    // Left landings open the feet by the turn; right landings bring them parallel again.
    EXPECT_NEAR(rel.yaw, s.swing == Foot::Left ? 2 * w * Ts : 0.0, 1e-12);
    // Walk-frame advance per step in its own heading.
    EXPECT_NEAR(s.c.length, vx * Ts, 1e-12);
  }
}

TEST(FootstepPlanner, ClampsAndFlagsUnreachableCommands) {
  auto pl = make();
  const auto& L = pl.params().limits;
  const auto st = pl.update(0.0, {1.0, -0.5, -3.0, true});
  EXPECT_TRUE(st.forward_clamped);
  EXPECT_TRUE(st.lateral_clamped);
  EXPECT_TRUE(st.turn_clamped);
  check_plan(pl);
  const double d = pl.params().half_separation;
  for (const auto& s : pl.steps()) {
    EXPECT_TRUE(s.status.forward_clamped);
    EXPECT_TRUE(s.status.turn_clamped);
    const Pose2D rel = s.stance.relative(s.to);
    if (s.swing == Foot::Right) {  // leading foot for -vy and -yaw: limits reached exactly
      EXPECT_NEAR(rel.yaw, -L.max_turn, 1e-12);
      EXPECT_NEAR(s.c.length, std::hypot(L.max_forward, L.max_lateral), 1e-12);
    } else {
      EXPECT_NEAR(rel.yaw, 0, 1e-12);
      EXPECT_NEAR(s.c.length, L.max_forward, 1e-12);
      EXPECT_NEAR(rel.y, 2 * d, 1e-12);
    }
  }
  // Within limits: no flags.
  const auto ok = pl.update(0.01, {0.1, 0.0, 0.0, true});
  EXPECT_FALSE(ok.any());
  // Non-finite commands are refused and the previous one stays in force.
  const auto before = pl.steps().back().to;
  const auto bad = pl.update(0.02, {std::nan(""), 0, 0, true});
  EXPECT_TRUE(bad.invalid);
  EXPECT_DOUBLE_EQ(pl.steps().back().to.x, before.x);
  EXPECT_EQ(pl.command().vx, 0.1);
}

TEST(FootstepPlanner, StopsWithFeetSideBySide) {
  auto pl = make();
  const auto& P = pl.params();
  const double d = P.half_separation;
  double t = 0;
  for (; t < 2.0; t += 0.01) pl.update(t, {0.2, 0, 0.3, true});
  pl.update(t, {0.2, 0, 0.3, false});
  check_plan(pl);
  const auto& last = pl.steps().back();
  ASSERT_TRUE(last.closing);
  // Exactly one step after the committed ones.
  const auto& prev = pl.steps()[pl.steps().size() - 2];
  EXPECT_LE(prev.t_liftoff, t + P.commit_ahead);
  EXPECT_GT(prev.t_end, t);
  const Pose2D rel = last.stance.relative(last.to);
  EXPECT_NEAR(rel.x, 0, 1e-12);
  EXPECT_NEAR(std::abs(rel.y), 2 * d, 1e-12);
  EXPECT_NEAR(rel.yaw, 0, 1e-12);
  for (; t < last.t_end + 1.0; t += 0.01) pl.update(t, {0.2, 0, 0.3, false});
  const auto g = pl.sample(t);
  EXPECT_EQ(g.phase, GaitPhase::Standing);
  EXPECT_NEAR(g.left.relative(g.right).y, -2 * d, 1e-12);
  // After the retain time the finished steps are folded into the standing poses.
  EXPECT_TRUE(pl.steps().empty());
  // Walking again starts with a new initial shift from the current time.
  pl.update(t, {0.1, 0, 0, true});
  ASSERT_FALSE(pl.steps().empty());
  EXPECT_TRUE(pl.steps().front().first);
  EXPECT_NEAR(pl.steps().front().t_liftoff, t + P.initial_shift_duration, 1e-12);
  const auto& f = pl.steps().front();
  EXPECT_NEAR(f.stance.relative(f.from).y, side_sign(f.swing) * 2 * d, 1e-12);  // side by side
}

TEST(FootstepPlanner, ReplansOnlyFutureSteps) {
  auto pl = make();
  const WalkCommand fast{0.2, 0, 0, true}, slow{0.1, 0.02, 0, true};
  pl.update(0.0, fast);
  const auto original = pl.steps();
  const double t = 1.05;
  pl.update(t, slow);
  check_plan(pl);
  const auto& now = pl.steps();
  std::size_t committed = 0;
  for (const auto& s : original) committed += s.t_liftoff <= t + pl.params().commit_ahead;
  ASSERT_GE(committed, 2u);
  for (std::size_t i = 0; i < committed; ++i) {
    EXPECT_DOUBLE_EQ(now[i].to.x, original[i].to.x);
    EXPECT_DOUBLE_EQ(now[i].to.y, original[i].to.y);
    EXPECT_DOUBLE_EQ(now[i].t_end, original[i].t_end);
  }
  const double Ts = pl.params().timing.period();
  for (std::size_t i = committed; i < now.size(); ++i) {
    EXPECT_GT(now[i].t_liftoff, t + pl.params().commit_ahead);
    EXPECT_NEAR(now[i].stance.relative(now[i].to).x, 0.1 * Ts, 1e-12);
  }
}

TEST(FootstepPlanner, StepVectorCommand) {
  auto pl = make();
  const auto& T = pl.params().timing;
  const StepVector c{T.single_support, T.double_support, 0.05, 0.3};
  pl.update(0.0, walk_command_from(c));
  for (const auto& s : pl.steps()) {
    // Forward part every step; the lateral part is doubled on left steps, absent on right ones.
    if (s.swing == Foot::Left) {
      EXPECT_NEAR(s.c.length, std::hypot(0.05 * std::cos(0.3), 2 * 0.05 * std::sin(0.3)), 1e-12);
    } else {
      EXPECT_NEAR(s.c.length, 0.05 * std::cos(0.3), 1e-12);
      EXPECT_NEAR(s.c.direction, 0, 1e-12);
    }
  }
}

TEST(FootstepPlanner, SampleTimeline) {
  auto pl = make();
  const auto& P = pl.params();
  EXPECT_EQ(pl.sample(0.0).phase, GaitPhase::Standing);
  pl.update(0.0, {0.1, 0, 0, true});
  const auto& s1 = pl.steps()[0];
  auto g = pl.sample(0.1);
  EXPECT_EQ(g.phase, GaitPhase::DoubleSupport);
  EXPECT_EQ(g.from, Support::Both);
  EXPECT_EQ(g.to, Support::Left);
  EXPECT_NEAR(g.fraction(), 0.1 / P.initial_shift_duration, 1e-12);
  g = pl.sample(s1.t_liftoff + 0.1);
  EXPECT_EQ(g.phase, GaitPhase::SingleSupport);
  EXPECT_EQ(g.from, Support::Left);
  EXPECT_EQ(g.step, &s1);
  g = pl.sample(s1.t_touchdown + 0.01);
  EXPECT_EQ(g.phase, GaitPhase::DoubleSupport);
  EXPECT_EQ(g.from, Support::Left);
  EXPECT_EQ(g.to, Support::Right);
  EXPECT_NEAR(g.right.x, s1.to.x, 1e-15);
  EXPECT_FALSE(pl.sample(P.plan_ahead - 0.01).beyond_plan);
  EXPECT_TRUE(pl.sample(P.plan_ahead + 10).beyond_plan);
}

// Walking 0.1 m/s, updated to mid-swing of the second step: that step (as planned) and the time.
std::pair<Footstep, double> mid_second_swing(FootstepPlanner& pl) {
  pl.update(0.0, {0.1, 0, 0, true});
  const Footstep second = pl.steps()[1];
  const double now = 0.5 * (second.t_liftoff + second.t_touchdown);
  pl.update(now, {0.1, 0, 0, true});
  return {second, now};
}

TEST(FootstepPlanner, RetargetMovesALandingInFlightAndTheWalkGoesOnFromThere) {
  auto pl = make();
  const auto [second, now] = mid_second_swing(pl);
  const std::vector<Footstep> before = pl.steps();
  const Eigen::Vector2d moved(second.to.x + 0.02, second.to.y + 0.03 * (second.swing == Foot::Left ? 1 : -1));
  ASSERT_TRUE(pl.retarget(now, second.index, moved));
  const auto& after = pl.steps();
  check_plan(pl);
  std::size_t k = 0;
  while (after[k].index != second.index) {
    EXPECT_DOUBLE_EQ(after[k].to.x, before[k].to.x) << "earlier steps stay";
    ++k;
  }
  EXPECT_DOUBLE_EQ(after[k].to.x, moved.x());
  EXPECT_DOUBLE_EQ(after[k].to.y, moved.y());
  EXPECT_DOUBLE_EQ(after[k].t_touchdown, second.t_touchdown) << "timing unchanged";
  // Every later step is the old plan shifted by the same offset (straight walk, no turn).
  for (std::size_t j = k + 1; j < std::min(after.size(), before.size()); ++j) {
    EXPECT_NEAR(after[j].to.x - before[j].to.x, 0.02, 1e-12) << j;
    EXPECT_NEAR(after[j].to.y - before[j].to.y, moved.y() - second.to.y, 1e-12) << j;
  }
  // A step that has landed cannot be moved; an unknown index neither.
  EXPECT_FALSE(pl.retarget(second.t_touchdown + 0.01, second.index, moved));
  EXPECT_FALSE(pl.retarget(now, 999, moved));
}

TEST(FootstepPlanner, HastenLandsTheStepInFlightSoonerAndTheWalkGoesOnFromItsNewEnd) {
  auto pl = make();
  const auto [second, now] = mid_second_swing(pl);
  const std::vector<Footstep> before = pl.steps();
  const double sooner = second.t_touchdown - 0.05;
  ASSERT_TRUE(pl.hasten(now, second.index, sooner));
  const auto& after = pl.steps();
  std::size_t k = 0;
  while (after[k].index != second.index) ++k;
  EXPECT_DOUBLE_EQ(after[k].t_touchdown, sooner);
  EXPECT_NEAR(after[k].t_end, second.t_end - 0.05, 1e-12) << "the double support keeps its length";
  EXPECT_NEAR(after[k].c.single_support, second.c.single_support - 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(after[k].to.x, second.to.x) << "where it lands stays";
  // Every later step: the old plan 0.05 s earlier, same places.
  for (std::size_t j = k + 1; j < std::min(after.size(), before.size()); ++j) {
    EXPECT_DOUBLE_EQ(after[j].t_liftoff, after[j - 1].t_end) << j;
    EXPECT_NEAR(after[j].t_liftoff, before[j].t_liftoff - 0.05, 1e-12) << j;
    EXPECT_NEAR(after[j].t_touchdown, before[j].t_touchdown - 0.05, 1e-12) << j;
    EXPECT_DOUBLE_EQ(after[j].to.x, before[j].to.x) << j;
  }
  // The phase at `now` is still the same single support, further along.
  const GaitSample g = pl.sample(now);
  EXPECT_EQ(g.phase, GaitPhase::SingleSupport);
  EXPECT_NEAR(g.duration, second.c.single_support - 0.05, 1e-12);
  // Refused: later than planned, at or before now, a landed or an unlifted step, an unknown one.
  EXPECT_FALSE(pl.hasten(now, second.index, sooner + 0.01));
  EXPECT_FALSE(pl.hasten(now, second.index, now));
  EXPECT_FALSE(pl.hasten(now, second.index, std::nan("")));
  EXPECT_FALSE(pl.hasten(sooner + 0.01, second.index, sooner + 0.005));
  EXPECT_FALSE(pl.hasten(now, after[k + 1].index, after[k + 1].t_touchdown - 0.01)) << "not yet lifted off";
  EXPECT_FALSE(pl.hasten(now, 999, now + 0.01));
  EXPECT_DOUBLE_EQ(pl.steps()[k].t_touchdown, sooner) << "a refusal changes nothing";
}

TEST(FootstepPlanner, StepOutOfStandingTakesOneQuickStepClosesTheFeetAndStandsAgain) {
  auto pl = make();
  const FootstepPlannerParams& P = pl.params();
  pl.update(0.0, {});
  const double now = 1.0;
  pl.update(now, {});
  ASSERT_TRUE(pl.step_out(now, Foot::Left, 0.1));
  ASSERT_EQ(pl.steps().size(), 2u);
  check_plan(pl);
  const Footstep out = pl.steps()[0], close = pl.steps()[1];
  EXPECT_EQ(out.swing, Foot::Left);
  EXPECT_TRUE(out.first);
  EXPECT_FALSE(out.closing);
  EXPECT_DOUBLE_EQ(out.t_begin, now);
  EXPECT_DOUBLE_EQ(out.t_liftoff, now + 0.1) << "the short shift, not the walk's initial_shift_duration";
  EXPECT_DOUBLE_EQ(out.to.x, out.from.x) << "in place until retargeted";
  EXPECT_DOUBLE_EQ(out.to.y, out.from.y);
  EXPECT_EQ(close.swing, Foot::Right);
  EXPECT_TRUE(close.closing);
  // The shift moves the ZMP support from both feet to the stance (right) foot in 0.1 s.
  GaitSample g = pl.sample(now + 0.05);
  EXPECT_EQ(g.phase, GaitPhase::DoubleSupport);
  EXPECT_EQ(g.from, Support::Both);
  EXPECT_EQ(g.to, Support::Right);
  EXPECT_NEAR(g.fraction(), 0.5, 1e-9);
  EXPECT_EQ(pl.sample(now + 0.15).phase, GaitPhase::SingleSupport);
  EXPECT_EQ(pl.sample(close.t_end + 0.01).phase, GaitPhase::Standing);
  // No second recovery while one is under way, nor while walking.
  EXPECT_FALSE(pl.step_out(now + 0.2, Foot::Right, 0.1));
  // Moved outward, the closing foot lands beside it: feet side by side, 2d apart, standing again.
  ASSERT_TRUE(pl.retarget(now + 0.2, out.index, {out.to.x + 0.03, out.to.y + 0.03}));
  const Footstep moved_close = pl.steps()[1];
  EXPECT_TRUE(moved_close.closing);
  EXPECT_NEAR(moved_close.to.x, out.to.x + 0.03, 1e-12);
  EXPECT_NEAR(moved_close.to.y, out.to.y + 0.03 - 2 * P.half_separation, 1e-12);
  for (double t = now + 0.2; t < moved_close.t_end + 1.0; t += 0.01) pl.update(t, {});
  EXPECT_FALSE(pl.walking());
  EXPECT_EQ(pl.sample(moved_close.t_end + 1.0).phase, GaitPhase::Standing);

  auto walking = make();
  walking.update(0.0, {0.1, 0, 0, true});
  EXPECT_FALSE(walking.step_out(0.01, Foot::Left, 0.1));
  EXPECT_FALSE(make().step_out(0.0, Foot::Left, 0.0)) << "a shift of no time";
}

TEST(FootstepPlanner, AWalkAfterAStepOutNumbersItsStepsOn) {
  auto pl = make();
  pl.update(0.0, {});
  ASSERT_TRUE(pl.step_out(0.0, Foot::Right, 0.1));
  const int last = pl.steps().back().index;
  const double t_end = pl.steps().back().t_end;
  pl.update(t_end + 0.01, {0.1, 0, 0, true});  // the closing step is still retained
  const auto& st = pl.steps();
  ASSERT_GT(st.size(), 2u);
  EXPECT_EQ(st.front().index, last);
  EXPECT_EQ(st[1].index, last + 1) << "an index names one step";
  EXPECT_TRUE(st[1].first);
  check_plan(pl);
}
