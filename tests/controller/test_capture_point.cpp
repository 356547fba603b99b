// Capture point (core/capture_point.hpp) against the analytic LIPM (core/lipm.hpp): the prediction
// with a held ZMP is what the pendulum does, a COM started on its capture point comes to rest over
// the ZMP, and the ZMP that reaches a target capture point gets there.
#include <gtest/gtest.h>

#include <cmath>

#include "darwin/controller/capture_point.hpp"
#include "darwin/controller/lipm.hpp"

namespace {

using namespace darwin::controller;

constexpr double kZc = 0.2, kG = 9.81;

TEST(CapturePoint, PredictionMatchesTheAnalyticPendulum) {
  const auto lipm = LipmAnalytic::create(kZc, kG);
  ASSERT_TRUE(lipm);
  const double w = lipm_omega(kZc, kG);
  EXPECT_NEAR(w, 1.0 / lipm->time_constant(), 1e-12);
  const Eigen::Vector2d com(0.01, -0.02), vel(0.15, 0.05), zmp(0.03, 0.01);
  for (double t : {0.0, 0.05, 0.2, 0.4}) {
    const LipmAxisState x = lipm->propagate({com.x(), vel.x()}, zmp.x(), t);
    const LipmAxisState y = lipm->propagate({com.y(), vel.y()}, zmp.y(), t);
    const Eigen::Vector2d expected = capture_point({x.position, y.position}, {x.velocity, y.velocity}, w);
    const Eigen::Vector2d predicted = predicted_capture_point(capture_point(com, vel, w), zmp, w, t);
    EXPECT_NEAR((predicted - expected).norm(), 0.0, 1e-12) << "t = " << t;
  }
}

TEST(CapturePoint, AComStartedOnItsCapturePointComesToRestThere) {
  const auto lipm = LipmAnalytic::create(kZc, kG);
  const double w = lipm_omega(kZc, kG);
  // ZMP held at the capture point of the initial state: the COM converges to it, velocity to 0.
  const double c0 = 0.0, v0 = 0.2, p = capture_point({c0, 0}, {v0, 0}, w).x();
  const LipmAxisState s = lipm->propagate({c0, v0}, p, 3.0);
  EXPECT_NEAR(s.position, p, 1e-4);
  EXPECT_NEAR(s.velocity, 0.0, 1e-3);
  // Any other held ZMP lets it run away.
  const LipmAxisState away = lipm->propagate({c0, v0}, p - 0.01, 3.0);
  EXPECT_GT(std::abs(away.velocity), 1.0);
}

TEST(CapturePoint, ZmpToReachATargetGetsThere) {
  const double w = lipm_omega(kZc, kG);
  const Eigen::Vector2d cp(0.05, 0.02), target(0.0, 0.0);
  const Eigen::Vector2d p = zmp_to_reach(cp, target, w, 0.3);
  EXPECT_NEAR((predicted_capture_point(cp, p, w, 0.3) - target).norm(), 0.0, 1e-12);
  // To pull the capture point back it must lie beyond it (the pendulum pushes away from the ZMP).
  EXPECT_GT(p.x(), cp.x());
  EXPECT_EQ(lipm_omega(-1.0), 0.0);
}

}  // namespace
