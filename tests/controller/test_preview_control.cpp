// Preview control on the ideal cart-table model (paper Fig. 5 and 6).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "darwin/controller/preview_control.hpp"
#include "test_helpers.hpp"

using namespace darwin::controller;
using namespace darwin::controller::test;

TEST(CartTable, DiscreteModelMatchesContinuousJerkIntegration) {
  auto m = CartTableModel::create({0.2, 0.01, 9.81});
  ASSERT_TRUE(m) << m.error();
  // Constant jerk j from rest: x = j t^3 / 6 exactly.
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int k = 0; k < 10; ++k) x = m->step(x, 2.0);
  const double t = 0.1;
  EXPECT_NEAR(x(0), 2.0 * t * t * t / 6, 1e-15);
  EXPECT_NEAR(x(1), 2.0 * t * t / 2, 1e-15);
  EXPECT_NEAR(x(2), 2.0 * t, 1e-15);
  EXPECT_NEAR(m->zmp(x), x(0) - 0.2 / 9.81 * x(2), 1e-15);
}

TEST(PreviewControl, GainsReportedWithTheirParameters) {
  auto pc = PreviewController::create({});
  ASSERT_TRUE(pc) << pc.error();
  const auto& g = pc->gains();
  EXPECT_EQ(g.horizon_steps, 160);
  ASSERT_EQ(g.gp.size(), 160u);
  // Gp(1) = -Gi by construction of the Katayama form.
  EXPECT_NEAR(g.gp[0], -g.gi, 1e-9 * std::abs(g.gi));
  // Paper Fig. 5: the preview gain becomes negligible towards the end of the horizon.
  const double gmax = std::abs(*std::max_element(g.gp.begin(), g.gp.end(),
                                                 [](double a, double b) { return std::abs(a) < std::abs(b); }));
  EXPECT_LT(std::abs(g.gp.back()), 1e-3 * gmax);
  EXPECT_GT(g.gi, 0);
  const std::string report = format_gains(g);
  EXPECT_NE(report.find("z_c = 0.2000 m"), std::string::npos) << report;
  EXPECT_NE(report.find("T = 0.0100 s"), std::string::npos) << report;
  EXPECT_NE(report.find("N = 160"), std::string::npos) << report;
  EXPECT_NE(report.find("Gi = "), std::string::npos) << report;
  EXPECT_NE(report.find("Gx = ["), std::string::npos) << report;
  std::cout << report;
}

TEST(PreviewControl, RestStateIsAnEquilibrium) {
  auto pc = PreviewController::create({});
  ASSERT_TRUE(pc);
  const std::vector<double> ref(pc->horizon_steps() + 1, 0.037);
  PreviewAxisState s = pc->rest_state(0.037);
  for (int k = 0; k < 500; ++k) {
    auto st = pc->step(s, ref);
    ASSERT_TRUE(st);
    EXPECT_NEAR(st->jerk, 0.0, 1e-9);
  }
  EXPECT_NEAR(s.x(0), 0.037, 1e-12);
}

TEST(PreviewControl, StepRejectsShortReferenceAndAppliesUs) {
  auto pc = PreviewController::create({});
  ASSERT_TRUE(pc);
  PreviewAxisState s = pc->rest_state(0.0);
  const PreviewAxisState before = s;
  std::vector<double> ref(pc->horizon_steps(), 0.0);  // one short
  EXPECT_FALSE(pc->step(s, ref));
  EXPECT_EQ(s.x, before.x);
  EXPECT_EQ(s.error_sum, before.error_sum);
  ref.push_back(0.0);
  // Eq. 11: u = ... - u_s, so at rest u = -u_s.
  auto st = pc->step(s, ref, 2.5);
  ASSERT_TRUE(st);
  EXPECT_NEAR(st->jerk, -2.5, 1e-12);
}

// Paper Fig. 6: on the ideal model the ZMP follows a walking reference closely.
TEST(PreviewControl, TracksWalkingZmpReferenceWithinOneCentimetre) {
  auto pc = PreviewController::create({});
  ASSERT_TRUE(pc);
  FootstepPlannerParams pp;
  ZmpReferenceParams zp;
  for (double vx : {0.0, 0.1, 0.2, 0.26}) {
    WalkCommand cmd{vx, 0.0, 0.0, true};
    const auto ref = walking_reference(pp, zp, cmd, 6.0, 9.0, 0.01);
    const auto rx = run_axis(*pc, ref.x), ry = run_axis(*pc, ref.y);
    double ex = 0, ey = 0, ex_all = 0;
    for (std::size_t k = 0; k < ref.x.size(); ++k) {
      ex_all = std::max(ex_all, std::abs(rx.zmp[k] - ref.x[k]));
      if (k < 100) continue;  // settling: the first second
      ex = std::max(ex, std::abs(rx.zmp[k] - ref.x[k]));
      ey = std::max(ey, std::abs(ry.zmp[k] - ref.y[k]));
    }
    std::cout << "vx " << vx << ": max |ZMP error| x " << ex * 1000 << " mm, y " << ey * 1000
              << " mm (x incl. start " << ex_all * 1000 << " mm)\n";
    EXPECT_LT(ex, 0.01) << "vx " << vx;
    EXPECT_LT(ey, 0.01) << "vx " << vx;
    // The COM ends at rest above the final ZMP.
    EXPECT_NEAR(rx.pos.back(), ref.x.back(), 1e-3);
    EXPECT_NEAR(ry.pos.back(), ref.y.back(), 1e-3);
  }
}

TEST(PreviewControl, LongerHorizonTracksBetter) {
  // Sanity that the preview matters: 0.2 s of preview tracks the same walk much worse.
  FootstepPlannerParams pp;
  const auto ref = walking_reference(pp, {}, {0.2, 0, 0, true}, 6.0, 9.0, 0.01);
  PreviewParams shortp;
  shortp.horizon = 0.2;
  auto pc_long = PreviewController::create({});
  auto pc_short = PreviewController::create(shortp);
  ASSERT_TRUE(pc_long && pc_short);
  auto err = [&](const PreviewController& pc) {
    const auto r = run_axis(pc, ref.y);
    double e = 0;
    for (std::size_t k = 100; k < ref.y.size(); ++k) e = std::max(e, std::abs(r.zmp[k] - ref.y[k]));
    return e;
  };
  EXPECT_LT(2 * err(*pc_long), err(*pc_short));
}
