// StepAdjuster (core/step_adjuster.hpp): nothing moves below the trigger (the plan stays bit for bit),
// a push moves the landing in flight towards the capture-point error at a bounded rate and within the
// limits, a steady offset is not a push, and a landing moved to the limits is reachable by the leg
// IK while the pattern generator walks on; a push the landing cannot follow (towards the stance
// side, or past the limits) lands the foot in flight sooner, a little per tick, without a jump.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "darwin/controller/step_adjuster.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

namespace {

using namespace darwin::controller;

FootstepPlanner walking_planner() {
  auto p = FootstepPlanner::create({});
  EXPECT_TRUE(p);
  p->update(0.0, {0.1, 0, 0, true});
  return std::move(*p);
}

const Footstep* in_flight(const FootstepPlanner& pl, double now) {
  for (const auto& s : pl.steps())
    if (s.t_liftoff <= now && now < s.t_touchdown) return &s;
  return nullptr;
}

// The pattern generator with darwin-walk's gait.
PatternGeneratorParams darwin_walk_gait() {
  PatternGeneratorParams gp;
  gp.planner.timing.single_support = 0.4;
  gp.planner.timing.double_support = 0.1;
  gp.swing.lift_height = 0.02;
  return gp;
}

TEST(StepAdjuster, BelowTheTriggerNothingMoves) {
  auto adj = StepAdjuster::create({});
  ASSERT_TRUE(adj);
  auto pl = walking_planner();
  for (int k = 0; k < 500; ++k) {
    const double now = k * 0.01;
    pl.update(now, {0.1, 0, 0, true});
    const double e = 0.035 * std::sin(k * 0.3);  // under the 0.04 m trigger
    EXPECT_FALSE(adj->update(now, {e, -e * 0.5}, pl.steps()));
  }
  EXPECT_EQ(adj->state().adjusted_steps, 0);
}

TEST(StepAdjuster, APushMovesTheLandingInFlightAtABoundedRateWithinTheLimits) {
  StepAdjusterParams p;
  p.warmup = 0.5;
  p.max_forward = 0.03;
  auto adj = StepAdjuster::create(p);
  auto pl = walking_planner();
  // Into the second step's swing (let the high-pass settle on zero error first).
  double now = 0;
  for (; !in_flight(pl, now) || in_flight(pl, now)->index < 2; now += 0.01) {
    pl.update(now, {0.1, 0, 0, true});
    adj->update(now, {0, 0}, pl.steps());
  }
  const Footstep step = *in_flight(pl, now);
  const double out = step.swing == Foot::Left ? 1.0 : -1.0;
  // A push outward for this swing foot and forward: 0.15 m of capture-point error.
  const Eigen::Vector2d error(0.10, out * 0.11);
  Eigen::Vector2d last(step.to.x, step.to.y);
  int moves = 0;
  for (; now < step.t_touchdown - p.min_time_to_touchdown - 1e-9; now += 0.01) {
    pl.update(now, {0.1, 0, 0, true});
    const auto r = adj->update(now, error, pl.steps());
    if (!r) continue;
    ASSERT_EQ(r->index, step.index);
    EXPECT_LE((r->to - last).norm(), p.max_rate * p.period + 1e-12) << "slewed";
    last = r->to;
    ASSERT_TRUE(pl.retarget(now, r->index, r->to));
    ++moves;
  }
  EXPECT_GT(moves, 5);
  const Eigen::Vector2d offset = last - Eigen::Vector2d(step.to.x, step.to.y);
  EXPECT_NEAR(offset.x(), p.max_forward, 1e-9) << "forward limit";
  EXPECT_NEAR(offset.y() * out, p.max_outward, 0.011) << "outward, up to the limit";
  EXPECT_EQ(adj->state().adjusted_steps, 1);
  // An inward error is held at max_inward (the feet must not collide).
  auto inward = StepAdjuster::create(p);
  auto pl2 = walking_planner();
  double t = 0;
  for (; !in_flight(pl2, t) || in_flight(pl2, t)->index < 2; t += 0.01) {
    pl2.update(t, {0.1, 0, 0, true});
    inward->update(t, {0, 0}, pl2.steps());
  }
  const Footstep s2 = *in_flight(pl2, t);
  const double out2 = s2.swing == Foot::Left ? 1.0 : -1.0;
  std::optional<StepRetarget> r2;
  for (int k = 0; k < 10; ++k, t += 0.01)
    if (auto r = inward->update(t, {0, -out2 * 0.2}, pl2.steps())) r2 = r;
  ASSERT_TRUE(r2);
  EXPECT_EQ(r2->index, s2.index);
  EXPECT_NEAR((r2->to.y() - s2.to.y) * out2, -p.max_inward, 1e-9);
}

// Walks the planner into the second step's swing with zero error (the high-pass settles), returns now.
double into_second_swing(FootstepPlanner& pl, StepAdjuster& adj) {
  double now = 0;
  for (; !in_flight(pl, now) || in_flight(pl, now)->index < 2; now += 0.01) {
    pl.update(now, {0.1, 0, 0, true});
    adj.update(now, {0, 0}, pl.steps());
  }
  return now;
}

TEST(StepAdjuster, APushTowardsTheStanceSideLandsTheFootInFlightSoonerWithinItsLimits) {
  StepAdjusterParams p;
  p.warmup = 0.5;
  p.max_hasten = 0.1;
  p.hasten_rate = 0.5;
  p.min_single_support = 0.1;  // the planner's default single support is 0.25 s
  auto adj = StepAdjuster::create(p);
  auto pl = walking_planner();
  double now = into_second_swing(pl, *adj);
  const Footstep step = *in_flight(pl, now);
  const double out = step.swing == Foot::Left ? 1.0 : -1.0;
  // Towards the stance side: the swing foot may move only max_inward that way.
  const Eigen::Vector2d error(0, -out * 0.12);
  double last = step.t_touchdown;
  int hastened = 0;
  for (int k = 0; k < 100 && in_flight(pl, now) && in_flight(pl, now)->index == step.index; ++k, now += 0.01) {
    pl.update(now, {0.1, 0, 0, true});
    if (auto r = adj->update(now, error, pl.steps())) pl.retarget(now, r->index, r->to);
    const auto h = adj->take_hasten();
    EXPECT_FALSE(adj->take_hasten()) << "taken once";
    if (!h) continue;
    ASSERT_EQ(h->index, step.index);
    EXPECT_LT(h->t_touchdown, last);
    EXPECT_GE(h->t_touchdown, last - p.hasten_rate * p.period - 1e-12) << "a little per tick";
    EXPECT_GE(h->t_touchdown, step.t_touchdown - p.max_hasten - 1e-12);
    EXPECT_GE(h->t_touchdown - step.t_liftoff, p.min_single_support - 1e-12);
    EXPECT_GT(h->t_touchdown - now, p.min_time_to_touchdown);
    ASSERT_TRUE(pl.hasten(now, h->index, h->t_touchdown));
    last = h->t_touchdown;
    ++hastened;
  }
  EXPECT_GT(hastened, 5);
  EXPECT_LT(last, step.t_touchdown - 0.05) << "landed sooner";
  EXPECT_EQ(adj->state().hastened_steps, 1);
  // Off (max_hasten 0, the default) and with the landing inside its limits: never.
  for (double max_hasten : {0.0, 0.1}) {
    StepAdjusterParams q = p;
    q.max_hasten = max_hasten;
    if (max_hasten > 0) q.gain = 0.5;  // 0.05 m of error asks for 0.025 m, inside max_outward
    auto a2 = StepAdjuster::create(q);
    auto pl2 = walking_planner();
    double t = into_second_swing(pl2, *a2);
    const Footstep s2 = *in_flight(pl2, t);
    const double out2 = s2.swing == Foot::Left ? 1.0 : -1.0;
    // Off: the same inward push; on: an outward push within max_outward.
    const Eigen::Vector2d e2 = max_hasten == 0 ? Eigen::Vector2d(0, -out2 * 0.12) : Eigen::Vector2d(0, out2 * 0.05);
    int moved = 0;
    for (int k = 0; k < 20; ++k, t += 0.01) {
      pl2.update(t, {0.1, 0, 0, true});
      if (auto r = a2->update(t, e2, pl2.steps())) moved += pl2.retarget(t, r->index, r->to);
      EXPECT_FALSE(a2->take_hasten()) << "max_hasten " << max_hasten;
    }
    EXPECT_GT(moved, 0) << "the push was seen (max_hasten " << max_hasten << ")";
  }
}

TEST(StepAdjuster, NothingMovesDuringTheWarmupNorDoesTheLandingChaseAnErrorSwingingBack) {
  StepAdjusterParams p;
  p.max_forward = 0.03;
  auto adj = StepAdjuster::create(p);
  auto pl = walking_planner();
  int moved = 0;
  double now = 0;
  for (; now < p.warmup - 0.005; now += 0.01) {
    pl.update(now, {0.1, 0, 0, true});
    moved += adj->update(now, {0.2, 0.2}, pl.steps()).has_value();
  }
  EXPECT_EQ(moved, 0) << "the estimate settles first";
  // After it: a push forward, then the error swings back; the landing moves forward only.
  auto adj2 = StepAdjuster::create(p);
  auto pl2 = walking_planner();
  for (now = 0; now < 1.2; now += 0.01) {
    pl2.update(now, {0.1, 0, 0, true});
    adj2->update(now, {0, 0}, pl2.steps());
  }
  // Start the push just after a lift-off, so the whole sequence acts on one step.
  while (!in_flight(pl2, now) || now - in_flight(pl2, now)->t_liftoff > 0.01) {
    now += 0.01;
    pl2.update(now, {0.1, 0, 0, true});
    adj2->update(now, {0, 0}, pl2.steps());
  }
  const int index = in_flight(pl2, now)->index;
  double last = -1;
  for (int k = 0; k < 12; ++k, now += 0.01) {
    pl2.update(now, {0.1, 0, 0, true});
    const double e = k < 6 ? 0.06 : -0.05;
    if (auto r = adj2->update(now, {e, 0}, pl2.steps())) {
      ASSERT_EQ(r->index, index);
      EXPECT_GE(adj2->state().offset.x(), last - 1e-12) << k;
      last = adj2->state().offset.x();
      pl2.retarget(now, r->index, r->to);
    }
  }
  EXPECT_NEAR(last, 0.03, 1e-9) << "it went to gain x the peak error (0.06), limited to max_forward";
}

TEST(StepAdjuster, ASteadyOffsetIsNotAPush) {
  auto adj = StepAdjuster::create({});
  auto pl = walking_planner();
  // The estimate sits 6 cm off the plan from the start: the high-pass takes it as the baseline.
  int moved = 0;
  for (int k = 0; k < 1000; ++k) {
    const double now = k * 0.01;
    pl.update(now, {0.1, 0, 0, true});
    moved += adj->update(now, {0.06, -0.02}, pl.steps()).has_value();
  }
  EXPECT_EQ(moved, 0);
}

TEST(StepAdjuster, ALandingMovedToTheLimitsIsReachableByTheLegs) {
  const PatternGeneratorParams gp = darwin_walk_gait();
  auto wpg = WalkingPatternGenerator::create(gp);
  ASSERT_TRUE(wpg);
  wpg->reset();
  StepAdjusterParams p;
  p.max_forward = p.max_backward = 0.03;  // the largest the configuration allows in use
  // Move every second step's landing to a corner of the limits, alternating corners; IK must hold.
  int moved = 0;
  for (int k = 0; k < 800; ++k) {
    TickInput in;
    in.command = {0.1, 0, 0, true};
    const double now = k * wpg->period();
    for (const auto& s : wpg->planner().steps())
      if (s.t_liftoff <= now && now < s.t_touchdown && s.index % 2 == 0) {
        const double out = s.swing == Foot::Left ? 1.0 : -1.0;
        const double fwd = (s.index / 2) % 2 ? p.max_forward : -p.max_backward;
        // The planned landing before any move: the stance foot + one nominal step (0.05 m forward).
        in.retarget = StepRetarget{s.index, {s.stance.x + 0.05 + fwd, s.stance.y + out * (0.084 + p.max_outward)}};
        ++moved;
        break;
      }
    const TickOutput out = wpg->tick(in);
    ASSERT_EQ(out.status, TickStatus::Ok) << "tick " << k << ": " << to_string(out.status);
  }
  EXPECT_GT(moved, 50);
}

// A touch-down brought forward a little per tick (what the adjuster asks): the pattern generator
// lands the foot sooner, its swing foot moves on without a jump, and the legs stay solvable.
TEST(StepAdjuster, AHastenedLandingKeepsTheSwingFootContinuousAndTheLegsSolvable) {
  const PatternGeneratorParams gp = darwin_walk_gait();
  auto nominal = WalkingPatternGenerator::create(gp);
  auto hastened = WalkingPatternGenerator::create(gp);
  ASSERT_TRUE(nominal && hastened);
  nominal->reset();
  hastened->reset();
  const double T = nominal->period(), rate = 0.5, max_hasten = 0.1;
  int target = 0;
  double nominal_touchdown = 0, landed_nominal = -1, landed_hastened = -1;
  double max_jump_nominal = 0, max_jump_hastened = 0;
  Eigen::Vector3d last_n = Eigen::Vector3d::Zero(), last_h = Eigen::Vector3d::Zero();
  int asked = 0, applied = 0;
  for (int k = 0; k < 250; ++k) {
    const double now = k * T;
    TickInput in;
    in.command = {0.1, 0, 0, true};
    TickInput in_h = in;
    for (const auto& s : hastened->planner().steps())
      if (s.index == 2 && s.t_liftoff <= now && now < s.t_touchdown) {
        if (target == 0) target = s.swing == Foot::Left ? 1 : 2, nominal_touchdown = s.t_touchdown;
        const double want = std::max({nominal_touchdown - max_hasten, s.t_touchdown - rate * T, now + 2 * T});
        if (want < s.t_touchdown) in_h.hasten = StepHasten{s.index, want}, ++asked;
      }
    const TickOutput a = nominal->tick(in), b = hastened->tick(in_h);
    ASSERT_EQ(a.status, TickStatus::Ok) << k;
    ASSERT_EQ(b.status, TickStatus::Ok) << k << ": " << to_string(b.status);
    applied += b.hastened;
    if (target == 0) continue;
    const Eigen::Vector3d pn = (target == 1 ? a.left_foot : a.right_foot).position;
    const Eigen::Vector3d ph = (target == 1 ? b.left_foot : b.right_foot).position;
    if (last_n.squaredNorm() > 0) {
      max_jump_nominal = std::max(max_jump_nominal, (pn - last_n).norm());
      max_jump_hastened = std::max(max_jump_hastened, (ph - last_h).norm());
    }
    last_n = pn, last_h = ph;
    if (landed_nominal < 0 && a.phase == GaitPhase::DoubleSupport) landed_nominal = now;
    if (landed_hastened < 0 && b.phase == GaitPhase::DoubleSupport) landed_hastened = now;
  }
  ASSERT_NE(target, 0);
  EXPECT_GT(asked, 10);
  EXPECT_EQ(applied, asked) << "every request in flight was applied";
  EXPECT_NEAR(landed_nominal - landed_hastened, max_hasten, T + 1e-9) << "landed max_hasten sooner";
  EXPECT_GT(max_jump_nominal, 0.001);
  EXPECT_LT(max_jump_hastened, 2.0 * max_jump_nominal) << "no jump: " << max_jump_hastened << " m in a tick";
}

// Standing (no walk): past the trigger the adjuster asks once for a step out with the foot on the
// capture point's side, and then moves that step's landing towards the error within the standing
// limits (fore-aft too); the pattern generator takes the step, closes the feet and stands again
// with IK holding all along. Below the trigger, or with step_out off, nothing moves.
TEST(StepAdjuster, StandingPastTheTriggerStepsOutWithTheFootOnThePushSideAndStandsAgain) {
  PatternGeneratorParams gp;
  gp.planner.timing.single_support = 0.4;
  gp.planner.timing.double_support = 0.1;
  gp.swing.lift_height = 0.02;
  StepAdjusterParams p;
  p.warmup = 0.5;
  for (const double push_y : {0.08, -0.08}) {
    auto wpg = WalkingPatternGenerator::create(gp);
    ASSERT_TRUE(wpg);
    wpg->reset();
    auto adj = StepAdjuster::create(p);
    ASSERT_TRUE(adj);
    const Foot expected = push_y > 0 ? Foot::Left : Foot::Right;
    int outs = 0, moves = 0;
    Eigen::Vector2d nominal(0, 0), last(0, 0);
    for (int k = 0; k < 400; ++k) {
      const double now = k * wpg->period();
      // A push at 1 s: 0.1 m forward and 0.08 m sideways of capture-point error for 0.3 s; its
      // rebound at 2.4 s (backwards, right after the recovery ended) steps out no more (rearm).
      Eigen::Vector2d error(0, 0);
      if (now >= 1.0 && now < 1.3) error = {0.1, push_y};
      if (now >= 2.4 && now < 2.7) error = {-0.1, -push_y};
      TickInput in;
      in.retarget = adj->update(now, error, wpg->planner().steps());
      in.step_out = adj->take_step_out();
      if (in.step_out) {
        ++outs;
        EXPECT_GE(now, 1.0);
        EXPECT_EQ(in.step_out->swing, expected);
        EXPECT_DOUBLE_EQ(in.step_out->shift_duration, p.step_out_shift);
      }
      if (in.retarget) {
        const Footstep& s = wpg->planner().steps().front();
        EXPECT_EQ(in.retarget->index, s.index);
        if (moves++ == 0) nominal = {s.to.x, s.to.y};
        last = in.retarget->to;
      }
      const TickOutput out = wpg->tick(in);
      ASSERT_EQ(out.status, TickStatus::Ok) << "tick " << k;
      if (in.step_out) EXPECT_TRUE(out.stepped_out);
    }
    EXPECT_EQ(outs, 1);
    EXPECT_EQ(adj->state().step_outs, 1);
    EXPECT_GT(moves, 0);
    // Forward to the standing limit, outward to max_outward.
    EXPECT_NEAR(last.x() - nominal.x(), p.standing_max_forward, 1e-9);
    EXPECT_NEAR(last.y() - nominal.y(), (push_y > 0 ? 1 : -1) * p.max_outward, 1e-9);
    EXPECT_FALSE(wpg->planner().walking()) << "standing again after the step and the closing step";
    const GaitSample g = wpg->planner().sample(399 * wpg->period());
    EXPECT_EQ(g.phase, GaitPhase::Standing);
    EXPECT_NEAR(std::abs(g.left.y - g.right.y), 2 * gp.planner.half_separation, 1e-9) << "feet closed";
    EXPECT_NEAR(g.left.x, g.right.x, 1e-9);
  }

  // Below the trigger, with step_out off, or pushed mostly sideways (step_out_sideways off): no step.
  struct Case {
    bool enabled;
    Eigen::Vector2d error;
  };
  for (const Case& c : {Case{true, {0.02, 0.03}}, Case{false, {0.1, 0.1}}, Case{true, {0.05, -0.1}}}) {
    StepAdjusterParams q = p;
    q.step_out = c.enabled;
    auto adj = StepAdjuster::create(q);
    auto pl = FootstepPlanner::create({});
    const Eigen::Vector2d error = c.error;
    for (int k = 0; k < 300; ++k) {
      const double now = k * 0.01;
      pl->update(now, {});
      EXPECT_FALSE(adj->update(now, now > 1 ? error : Eigen::Vector2d(0, 0), pl->steps()));
      EXPECT_FALSE(adj->take_step_out());
    }
  }
}

}  // namespace
