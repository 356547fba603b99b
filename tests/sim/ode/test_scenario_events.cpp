// Scenario inputs (pushes, buttons), fall detection and the held trunk's trajectory alone (no ODE;
// sim/ode/src/scenario_events.hpp, held_trunk.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "held_trunk.hpp"
#include "scenario_events.hpp"

using namespace darwin::sim::ode;

namespace {

Push push(double start, double duration, const Eigen::Vector3d& force) {
  Push p;
  p.start_s = start;
  p.duration_s = duration;
  p.force_world_n = force;
  return p;
}

std::string kinds(const std::vector<PlantEvent>& events) {
  std::string s;
  for (const auto& e : events) s += (s.empty() ? "" : ",") + e.kind;
  return s;
}

Eigen::Isometry3d trunk_at(double height, double tilt_about_x = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(0.1, -0.2, height));
  T.rotate(Eigen::AngleAxisd(tilt_about_x, Eigen::Vector3d::UnitX()));
  return T;
}

}  // namespace

TEST(ScenarioInputs, PushActsOverItsIntervalInSteps) {
  // Stepped as the plant does, t = n * 1 ms: on from step 1500 to 1599 inclusive.
  ScenarioInputs in({push(1.5, 0.1, {0, 8, 0})}, {});
  std::vector<PlantEvent> events;
  int steps_on = 0;
  for (int n = 0; n < 2000; ++n) {
    in.update(n * 0.001, events);
    if (!in.active_pushes().empty()) {
      ++steps_on;
      EXPECT_EQ(in.total_push_force(), Eigen::Vector3d(0, 8, 0));
    } else {
      EXPECT_EQ(in.total_push_force(), Eigen::Vector3d::Zero());
    }
  }
  EXPECT_EQ(steps_on, 100);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, "push_start");
  EXPECT_NEAR(events[0].time_s, 1.5, 1e-9);
  EXPECT_EQ(events[0].detail, "push 0 F=(0 8 0) N");
  EXPECT_EQ(events[1].kind, "push_end");
  EXPECT_NEAR(events[1].time_s, 1.6, 1e-9);
}

TEST(ScenarioInputs, OverlappingPushesAddInOrder) {
  ScenarioInputs in({push(0.0, 1.0, {1, 0, 0})}, {});
  in.add_push(push(0.5, 1.0, {0, 0, -2}));
  std::vector<PlantEvent> events;
  in.update(0.7, events);
  ASSERT_EQ(in.active_pushes().size(), 2u);
  EXPECT_EQ(in.active_pushes()[0].force_world_n, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(in.active_pushes()[1].force_world_n, Eigen::Vector3d(0, 0, -2));
  EXPECT_EQ(in.total_push_force(), Eigen::Vector3d(1, 0, -2));
  EXPECT_EQ(kinds(events), "push_start,push_start");
  in.update(1.2, events);
  EXPECT_EQ(in.total_push_force(), Eigen::Vector3d(0, 0, -2));
  EXPECT_EQ(kinds(events), "push_start,push_start,push_end");
}

TEST(ScenarioInputs, ButtonBitsAndTheirEvents) {
  ButtonPress start{0.2, 0.2, 0x02}, mode{0.3, 0.4, 0x01};
  ScenarioInputs in({}, {start, mode});
  std::vector<PlantEvent> events;
  const double times[] = {0.1, 0.25, 0.35, 0.45, 0.8};
  const std::uint8_t bits[] = {0, 2, 3, 1, 0};
  for (int i = 0; i < 5; ++i) {
    in.update(times[i], events);
    EXPECT_EQ(in.buttons(), bits[i]) << "t = " << times[i];
  }
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].kind + " " + events[0].detail, "button_down start");
  EXPECT_EQ(events[1].kind + " " + events[1].detail, "button_down mode");
  EXPECT_EQ(events[2].kind + " " + events[2].detail, "button_up start");
  EXPECT_EQ(events[3].kind + " " + events[3].detail, "button_up mode");
  EXPECT_DOUBLE_EQ(events[2].time_s, 0.45);
}

TEST(FallDetector, UprightAtStandingHeightIsNotAFall) {
  FallDetector d{FallParams{}};
  std::vector<PlantEvent> events;
  d.update(1.0, trunk_at(0.315, 0.3), Eigen::Vector3d::UnitZ(), events);
  EXPECT_FALSE(d.fallen());
  EXPECT_TRUE(events.empty());
}

TEST(FallDetector, TooLowIsAFallLatchedOnce) {
  FallDetector d{FallParams{}};  // 0.24 m
  std::vector<PlantEvent> events;
  d.update(1.0, trunk_at(0.25), Eigen::Vector3d::UnitZ(), events);
  EXPECT_FALSE(d.fallen());
  d.update(1.5, trunk_at(0.23), Eigen::Vector3d::UnitZ(), events);
  EXPECT_TRUE(d.fallen());
  ASSERT_TRUE(d.fall_time_s());
  EXPECT_EQ(*d.fall_time_s(), 1.5);
  d.update(2.0, trunk_at(0.05, 1.5), Eigen::Vector3d::UnitZ(), events);  // latched: no second event
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "fall");
  EXPECT_EQ(events[0].detail, "tilt 0 rad, trunk height 0.23 m");
  EXPECT_EQ(*d.fall_time_s(), 1.5);
  d.reset();
  EXPECT_FALSE(d.fallen());
  EXPECT_FALSE(d.fall_time_s());
}

TEST(FallDetector, TiltedPastTheLimitIsAFall) {
  FallDetector d{FallParams{}};  // 0.8 rad
  std::vector<PlantEvent> events;
  d.update(1.0, trunk_at(0.3, 0.79), Eigen::Vector3d::UnitZ(), events);
  EXPECT_FALSE(d.fallen());
  d.update(1.1, trunk_at(0.3, 0.81), Eigen::Vector3d::UnitZ(), events);
  EXPECT_TRUE(d.fallen());
}

TEST(FallDetector, MeasuredAgainstTheGroundNormalOnASlope) {
  // Ground tilted 0.7 rad about x: a trunk standing square on it is not fallen, an upright
  // (world-vertical) trunk is 0.7 rad off the normal, and one leaning the other way is.
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  FallParams p;
  p.min_trunk_height_m = 0.0;
  FallDetector square{p}, against{p};
  std::vector<PlantEvent> events;
  square.update(1.0, trunk_at(0.3, 0.7), n, events);
  EXPECT_FALSE(square.fallen());
  against.update(1.0, trunk_at(0.3, -0.2), n, events);
  EXPECT_TRUE(against.fallen());
}

// ---- held segments (sim/ode/src/held_trunk.hpp) ---------------------------------------------------

TEST(HeldTrunk, SmoothProgressIsContinuousAndPeaksAtOneOverMoveMinusRamp) {
  const double T = 5.0, ramp = 0.5, h = 1e-4;
  double prev_s = 0.0, prev_rate = 0.0, peak = 0.0, integral = 0.0;
  for (double t = 0.0; t <= T + 1e-9; t += h) {
    const Progress p = smooth_progress(t, T, ramp);
    EXPECT_GE(p.s, prev_s - 1e-12);
    EXPECT_LT(std::abs(p.rate - prev_rate), 1e-3) << t;  // the rate has no step
    integral += p.rate * h;
    peak = std::max(peak, p.rate);
    prev_s = p.s;
    prev_rate = p.rate;
  }
  EXPECT_NEAR(smooth_progress(0, T, ramp).s, 0.0, 1e-12);
  EXPECT_NEAR(smooth_progress(T, T, ramp).s, 1.0, 1e-12);
  EXPECT_NEAR(smooth_progress(T, T, ramp).rate, 0.0, 1e-12);
  EXPECT_NEAR(integral, 1.0, 1e-3);
  EXPECT_NEAR(peak, 1.0 / (T - ramp), 1e-9);
  EXPECT_NEAR(smooth_progress(T / 2, T, T / 2).rate, 2.0 / T, 1e-9);  // ramp = move/2: a raised cosine
  EXPECT_NEAR(smooth_progress(7.0, T, ramp).s, 1.0, 1e-12);          // after the move: held
}

TEST(HeldTrunk, SegmentsTurnAboutTheTrunkAxisAndMoveToPoses) {
  HoldSegment lift;
  lift.start_s = 0.0;
  lift.duration_s = lift.move_s = 1.0;
  lift.motion = HoldSegment::Motion::Pose;
  lift.orientation = *named_hold_pose("on_back");
  lift.height_m = 0.5;
  HoldSegment turn;
  turn.start_s = 1.0;
  turn.duration_s = 2.0;
  turn.move_s = 1.5;
  turn.motion = HoldSegment::Motion::Turn;
  turn.turn_axis = 0;  // the trunk's x, which points up when on its back
  turn.turn_rad = M_PI / 2;
  HeldTrunk held({lift, turn});
  EXPECT_EQ(held.segment_at(-0.1), -1);
  EXPECT_EQ(held.segment_at(0.0), 0);
  EXPECT_EQ(held.segment_at(1.0), 1);
  EXPECT_EQ(held.segment_at(3.0), -1);
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  start.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  held.begin(0, start);
  EXPECT_TRUE(held.pose_at(0.0).isApprox(start, 1e-12));
  const Eigen::Isometry3d back = held.end_pose();
  EXPECT_TRUE(back.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.5), 1e-12));
  EXPECT_TRUE((back.linear().transpose() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  held.begin(1, back);
  const Eigen::Isometry3d turned = held.end_pose();
  // A quarter turn about the (vertical) trunk x: trunk x still up, trunk y now along the old trunk z.
  EXPECT_TRUE((turned.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE((turned.linear() * Eigen::Vector3d::UnitY()).isApprox(back.linear() * Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(turned.translation().isApprox(back.translation(), 1e-12));
  EXPECT_EQ(held.describe(1), "held[1]: turn x +90 deg over 1.5 s");
}
