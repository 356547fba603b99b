// Analytic LIPM (paper eq. 4-5) and its cross-check against the preview controller's COM.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "darwin/controller/lipm.hpp"
#include "test_helpers.hpp"

using namespace darwin::controller;
using namespace darwin::controller::test;

namespace {

// RK4 on xddot = (x - p(t)) / Tc^2, independent of the closed form.
LipmAxisState rk4(LipmAxisState s, double tc, double p0, double p1, double T, int n) {
  const double h = T / n;
  auto p = [&](double t) { return p0 + (p1 - p0) * t / T; };
  auto f = [&](double t, double x, double v, double& dx, double& dv) {
    dx = v;
    dv = (x - p(t)) / (tc * tc);
  };
  for (int i = 0; i < n; ++i) {
    const double t = i * h;
    double k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
    f(t, s.position, s.velocity, k1x, k1v);
    f(t + h / 2, s.position + h / 2 * k1x, s.velocity + h / 2 * k1v, k2x, k2v);
    f(t + h / 2, s.position + h / 2 * k2x, s.velocity + h / 2 * k2v, k3x, k3v);
    f(t + h, s.position + h * k3x, s.velocity + h * k3v, k4x, k4v);
    s.position += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    s.velocity += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return s;
}

}  // namespace

TEST(Lipm, ClosedFormMatchesNumericalIntegration) {
  auto l = LipmAnalytic::create(0.2);
  ASSERT_TRUE(l) << l.error();
  EXPECT_NEAR(l->time_constant(), std::sqrt(0.2 / 9.81), 1e-15);
  const LipmAxisState s0{0.01, -0.05};
  for (double T : {0.05, 0.3, 0.8}) {
    const auto a = l->propagate(s0, 0.042, T);
    const auto n = rk4(s0, l->time_constant(), 0.042, 0.042, T, 20000);
    EXPECT_NEAR(a.position, n.position, 1e-10);
    EXPECT_NEAR(a.velocity, n.velocity, 1e-10);
    const auto al = l->propagate_linear(s0, 0.042, -0.042, T);
    const auto nl = rk4(s0, l->time_constant(), 0.042, -0.042, T, 20000);
    EXPECT_NEAR(al.position, nl.position, 1e-10);
    EXPECT_NEAR(al.velocity, nl.velocity, 1e-10);
  }
}

TEST(Lipm, PaperEquation4Form) {
  // [x_f; v_f Tc] = [C S; S C][x_i; v_i Tc] - (1/Tc)[int S p; int C p], constant p.
  auto l = LipmAnalytic::create(0.25);
  const double tc = l->time_constant(), T = 0.27, p = -0.03;
  const LipmAxisState s0{0.02, 0.1};
  const double C = std::cosh(T / tc), S = std::sinh(T / tc);
  const double int_s = tc * (C - 1) * p, int_c = tc * S * p;  // integrals of S_t, C_t times p
  const double xf = C * s0.position + S * s0.velocity * tc - int_s / tc;
  const double vf = (S * s0.position + C * s0.velocity * tc - int_c / tc) / tc;
  const auto a = l->propagate(s0, p, T);
  EXPECT_NEAR(a.position, xf, 1e-14);
  EXPECT_NEAR(a.velocity, vf, 1e-14);
}

// Preview COM against the analytic LIPM for the same piecewise-constant ZMP (no double support,
// so the reference is a staircase). In each single-support window [a, b] where the reference is
// the constant p, the analytic solution is started from the preview COM at a. The cart-table COM
// obeys the same ODE driven by its actual ZMP, so the difference d obeys
//   d'' = (d - e) / Tc^2,  d(a) = d'(a) = 0,  e = actual ZMP - p,
//   d(t) = -int_a^t e(s) sinh((t - s)/Tc) / Tc ds.
// With |e| <= E_m on tick m, |d(t_i)| <= sum_m E_m [cosh((t_i - t_m)/Tc) - cosh((t_i - t_m+1)/Tc)].
// E_m is the larger sampled error at the tick's ends plus T^2/8 max|xddot| (within a tick the
// jerk is constant, so ZMP'' = xddot, which bounds the ZMP's departure from the chord). That is
// the tolerance: derived from the measured ZMP error, nothing tuned.
TEST(Lipm, AgreesWithPreviewComForPiecewiseConstantZmp) {
  PreviewParams prm;
  auto pc = PreviewController::create(prm);
  auto l = LipmAnalytic::create(prm.model.com_height, prm.model.gravity);
  // A deliberately wrong pendulum (z_c 10 % high) must fail the same tolerance: the test has teeth.
  auto wrong = LipmAnalytic::create(1.1 * prm.model.com_height, prm.model.gravity);
  ASSERT_TRUE(pc && l && wrong);
  const double T = prm.model.period;
  FootstepPlannerParams pp;
  pp.timing = {0.5, 0.0};  // no double support: ZMP jumps between feet
  const auto ref = walking_reference(pp, {}, {0.15, 0, 0, true}, 5.0, 8.0, T);
  int windows = 0, wrong_caught = 0;
  double worst = 0, worst_fraction = 0, largest_bound = 0;
  for (const auto* axis : {&ref.x, &ref.y}) {
    const auto run = run_axis(*pc, *axis);
    const auto& r = *axis;
    // Constant pieces of the reference, trimmed by 10 ticks at each end (the ZMP cannot jump, so
    // right at a jump the error is the jump itself) and limited to 0.4 s (the bound grows like
    // cosh).
    std::size_t k = 1;
    while (k < r.size()) {
      std::size_t a = k;
      while (k < r.size() && r[k] == r[a]) ++k;
      std::size_t b = k - 1;
      if (b - a < 20) continue;
      a += 10;
      b = std::min(b - 10, a + 40);
      const double p = r[a];
      const double tc = l->time_constant();
      std::vector<double> E;  // per-tick error bound, tick m covers [t_m, t_m+1]
      for (std::size_t m = a; m < b; ++m)
        E.push_back(std::max(std::abs(run.zmp[m] - p), std::abs(run.zmp[m + 1] - p)) +
                    T * T / 8 * std::max(std::abs(run.acc[m]), std::abs(run.acc[m + 1])));
      const LipmAxisState s0{run.pos[a], run.vel[a]};
      bool caught = false;
      for (std::size_t i = a; i <= b; ++i) {
        const double t = (i - a) * T;
        const double x = l->propagate(s0, p, t).position;
        double bound = 1e-12;
        for (std::size_t m = a; m < i; ++m)
          bound += E[m - a] * (std::cosh((i - m) * T / tc) - std::cosh((i - m - 1.0) * T / tc));
        const double d = std::abs(x - run.pos[i]);
        ASSERT_LE(d, bound) << "window at tick " << a << ", t = " << t;
        caught = caught || std::abs(wrong->propagate(s0, p, t).position - run.pos[i]) > bound;
        worst = std::max(worst, d);
        largest_bound = std::max(largest_bound, bound);
        if (t > 0.05) worst_fraction = std::max(worst_fraction, d / bound);
      }
      ++windows;
      wrong_caught += caught;
    }
  }
  std::cout << windows << " windows, worst |x_preview - x_lipm| = " << worst * 1000
            << " mm, largest tolerance = " << largest_bound * 1000
            << " mm, worst fraction of the tolerance used = " << worst_fraction
            << "; wrong z_c caught in " << wrong_caught << " windows\n";
  EXPECT_GE(windows, 20);
  EXPECT_GT(wrong_caught, windows / 2);
  // The derived tolerance is itself small (a few mm), so the agreement is a real one.
  EXPECT_LT(largest_bound, 5e-3);
}
