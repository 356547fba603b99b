// Supervisory fuzzy controller (eq. 12): memberships, normalised weights, the output surface
// (Fig. 8), the LQR gains it blends, and its contracts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "darwin/controller/fuzzy_supervisor.hpp"
#include "test_helpers.hpp"

using namespace darwin::controller;

namespace {

FuzzySupervisor make(const FuzzySupervisorParams& p = {}) {
  auto s = FuzzySupervisor::create(p);
  EXPECT_TRUE(s) << s.error();
  return std::move(s).value();
}

// The crisp LQR gain by Riccati value iteration, sharing no code with the library's SDA.
Eigen::RowVector3d value_iteration_gain(double T, const std::array<double, 3>& q, double r) {
  Eigen::Matrix3d A;
  A << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  const Eigen::Vector3d B(T * T * T / 6, T * T / 2, T);
  const Eigen::Matrix3d Q = Eigen::Vector3d(q[0], q[1], q[2]).asDiagonal();
  Eigen::Matrix3d P = Q;
  for (int i = 0; i < 200000; ++i) {
    const double s = r + B.dot(P * B);
    const Eigen::RowVector3d K = (B.transpose() * P * A) / s;
    Eigen::Matrix3d next = A.transpose() * P * A - (A.transpose() * P * B) * K + Q;
    next = 0.5 * (next + next.transpose());
    if ((next - P).norm() <= 1e-15 * P.norm()) break;
    P = next;
  }
  return (B.transpose() * P * A) / (r + B.dot(P * B));
}

double max_rule_output(const FuzzySupervisor& s, const Eigen::Vector3d& X, bool min = false) {
  double best = min ? INFINITY : -INFINITY;
  for (int j = 0; j < kFuzzyRules; ++j) {
    const double v = s.rule_gain(0, j).dot(X);
    best = min ? std::min(best, v) : std::max(best, v);
  }
  return best;
}

}  // namespace

TEST(FuzzySupervisor, CrispLqrGainMatchesValueIterationAndStabilises) {
  const FuzzySupervisor s = make();
  const Eigen::RowVector3d K = s.lqr_gain();
  // Defaults Q = diag(1, 0, 0), R = 1e-6, T = 0.01 s.
  EXPECT_NEAR(K[0], 904.84, 0.05);
  EXPECT_NEAR(K[1], 185.62, 0.01);
  EXPECT_NEAR(K[2], 19.039, 0.001);
  const Eigen::RowVector3d Kv = value_iteration_gain(0.01, {1.0, 0.0, 0.0}, 1e-6);
  EXPECT_LT((K - Kv).norm() / Kv.norm(), 1e-6) << Kv;
  EXPECT_LT(s.dare_residual(), 1e-12);
  // Closed loop A - s B K for the default rule scales 0.5, 1, 1.5.
  EXPECT_NEAR(s.closed_loop_spectral_radius(1.0), 0.9512, 1e-3);
  EXPECT_NEAR(s.closed_loop_spectral_radius(0.5), 0.9843, 1e-3);
  EXPECT_NEAR(s.closed_loop_spectral_radius(1.5), 0.9417, 1e-3);
  EXPECT_GE(s.closed_loop_spectral_radius(0.0), 1.0 - 1e-12);  // no correction: the triple integrator
  // Near the continuous Butterworth pattern of radius (q/r)^(1/6) = 10 rad/s: [w^3, 2 w^2, 2 w].
  EXPECT_NEAR(K[0] / 1000.0, 1.0, 0.12);
  EXPECT_NEAR(K[1] / 200.0, 1.0, 0.1);
  EXPECT_NEAR(K[2] / 20.0, 1.0, 0.06);
  const std::string report = format_fuzzy_supervisor(s);
  EXPECT_NE(report.find("LQR K = [904.8"), std::string::npos) << report;
}

TEST(FuzzySupervisor, SimulatedComErrorDecays) {
  const FuzzySupervisor s = make();
  const auto& m = s.model();
  Eigen::Vector3d ex(0.02, 0.1, 1.0), ey(-0.01, 0.2, -2.0), crisp = ex, open = ex;
  const double e0 = ex.norm() + ey.norm();
  for (int k = 0; k < 300; ++k) {  // 3 s, the accelerations sweep all nine rules
    const double t = k * 0.01;
    const auto o = s.evaluate(4.0 * std::sin(7.0 * t), 4.0 * std::cos(5.0 * t), ex, ey);
    ASSERT_TRUE(o.valid);
    ex = m.step(ex, -o.u_s.x());  // eq. 11: u = ... - u_s
    ey = m.step(ey, -o.u_s.y());
    crisp = m.step(crisp, -s.crisp(crisp, crisp).x());
    open = m.step(open, 0.0);
  }
  EXPECT_LT(ex.norm() + ey.norm(), 1e-3 * e0);
  EXPECT_LT(crisp.norm(), 1e-4 * 1.0);
  EXPECT_GT(std::abs(open[0]), 1.0);  // without the supervisor the position error keeps growing
}

TEST(FuzzySupervisor, MembershipsAndWeights) {
  const FuzzySupervisor s = make();
  // mu(c) = 1, mu(c +- sigma) = 1/e (the paper's exp(-(a - c)^2 / sigma^2)).
  EXPECT_DOUBLE_EQ(s.membership(0, FuzzyTerm::Positive, 3.0), 1.0);
  EXPECT_NEAR(s.membership(1, FuzzyTerm::Zero, 1.5), std::exp(-1.0), 1e-15);
  EXPECT_NEAR(s.membership(0, FuzzyTerm::Negative, -1.5), std::exp(-1.0), 1e-15);
  int checked = 0;
  for (double ax = -8.0; ax <= 8.0; ax += 0.125)
    for (double ay = -8.0; ay <= 8.0; ay += 0.125) {
      const auto w = s.weights(ax, ay);
      double sum = 0;
      for (double v : w) {
        ASSERT_GE(v, 0.0);
        sum += v;
      }
      ASSERT_NEAR(sum, 1.0, 1e-12) << ax << " " << ay;
      if (std::abs(ax) <= 3.0 && std::abs(ay) <= 3.0) {  // inside the centres: exactly phi_j / sum phi
        double phi[kFuzzyRules], total = 0;
        for (int i = 0; i < 3; ++i)
          for (int l = 0; l < 3; ++l)
            total += phi[3 * i + l] = s.membership(0, FuzzyTerm(i), ax) * s.membership(1, FuzzyTerm(l), ay);
        for (int j = 0; j < kFuzzyRules; ++j) ASSERT_NEAR(w[j], phi[j] / total, 1e-14);
        ++checked;
      }
    }
  EXPECT_EQ(checked, 49 * 49);
  // At rest almost all the weight is on (Zero, Zero); at the crossover Zero and Positive tie.
  EXPECT_NEAR(s.weights(0, 0)[4], 0.9306, 1e-4);
  const auto w = s.weights(1.5, 0.0);
  EXPECT_NEAR(w[4], w[7], 1e-12);
  EXPECT_NEAR(s.weights(3, 3)[8], 0.9644, 1e-4);
}

TEST(FuzzySupervisor, DefaultsKeepWalkingInTheZeroSet) {
  // Cart-table COM acceleration of the default gait (T_ss 0.4 s, T_ds 0.1 s) at the 0.08 m step
  // limit: every sample must leave the (Zero, Zero) rule the strongest, and a push that needs the
  // sole edge (g / z_c * 0.05 m = 2.45 m/s^2) must move the weight to the outer set.
  FootstepPlannerParams pp;
  pp.timing.single_support = 0.4;
  pp.timing.double_support = 0.1;
  pp.limits.max_lateral = 0.06;
  WalkCommand cmd;
  cmd.vx = 0.16;
  cmd.walk = true;
  const auto ref = test::walking_reference(pp, {}, cmd, 8.0, 10.0, 0.01);
  auto pc = PreviewController::create({});
  ASSERT_TRUE(pc);
  const auto rx = test::run_axis(*pc, ref.x), ry = test::run_axis(*pc, ref.y);
  const FuzzySupervisor s = make();
  // The start is not steady walking: the plan shifts the ZMP from the first period on, and the COM
  // accelerates sideways at up to 4.5 m/s^2 for ~50 ms (the outer set engages there).
  double start_peak = 0;
  for (std::size_t k = 0; k < 10; ++k) start_peak = std::max(start_peak, std::abs(ry.acc[k]));
  EXPECT_NEAR(start_peak, 4.47, 0.05);
  double peak_x = 0, peak_y = 0, min_zero = 1;
  for (std::size_t k = 100; k < rx.acc.size(); ++k) {  // from 1 s: the first step is under way
    peak_x = std::max(peak_x, std::abs(rx.acc[k]));
    peak_y = std::max(peak_y, std::abs(ry.acc[k]));
    const auto w = s.weights(rx.acc[k], ry.acc[k]);
    ASSERT_EQ(std::max_element(w.begin(), w.end()) - w.begin(), 4) << "sample " << k;
    min_zero = std::min(min_zero, w[4]);
  }
  EXPECT_NEAR(peak_x, 1.25, 0.02);  // 1.15 in steady walking, 1.25 when stopping
  EXPECT_NEAR(peak_y, 1.36, 0.02);
  EXPECT_LT(std::max(peak_x, peak_y), 1.5);  // below the Zero / Positive crossover
  EXPECT_GT(min_zero, 0.3);
  const auto push = s.weights(0.0, 2.45);
  EXPECT_GT(push[5], push[4]);  // (Zero, Positive) beats (Zero, Zero)
}

TEST(FuzzySupervisor, ZeroErrorGivesZeroOutput) {
  const FuzzySupervisor s = make();
  for (double ax = -10; ax <= 10; ax += 0.5)
    for (double ay = -10; ay <= 10; ay += 0.5) {
      const auto o = s.evaluate(ax, ay, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      ASSERT_TRUE(o.valid);
      ASSERT_EQ(o.u_s.x(), 0.0);
      ASSERT_EQ(o.u_s.y(), 0.0);
    }
  EXPECT_EQ(s.crisp(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()).norm(), 0.0);
}

TEST(FuzzySupervisor, SurfaceIsContinuousBoundedAndShaped) {
  const FuzzySupervisor s = make();
  const Eigen::Vector3d X(0.01, 0.05, 0.5);  // 1 cm, 5 cm/s, 0.5 m/s^2 ahead of the plan
  const double kx = s.lqr_gain().dot(X);     // 28.6 m/s^3
  EXPECT_NEAR(kx, 904.84 * 0.01 + 185.62 * 0.05 + 19.039 * 0.5, 0.01);
  const double hi = max_rule_output(s, X), lo = max_rule_output(s, X, true);
  EXPECT_NEAR(hi, 1.5 * kx, 1e-9);
  EXPECT_NEAR(lo, 0.5 * kx, 1e-9);
  // Lipschitz over a grid: the largest neighbour step shrinks with the grid step.
  auto max_step = [&](double h) {
    double worst = 0;
    for (double ax = -8.0; ax <= 8.0; ax += h)
      for (double ay = -8.0; ay <= 8.0; ay += h) {
        const double u = s.surface(0, ax, ay, X);
        EXPECT_LE(u, hi + 1e-9);
        EXPECT_GE(u, lo - 1e-9);
        worst = std::max({worst, std::abs(s.surface(0, ax + h, ay, X) - u), std::abs(s.surface(0, ax, ay + h, X) - u)});
      }
    return worst;
  };
  const double step_coarse = max_step(0.08), step_fine = max_step(0.02);
  EXPECT_LT(step_coarse, 0.05 * kx);        // at most 5 % of K X per 0.08 m/s^2
  EXPECT_LT(step_fine, 0.3 * step_coarse);  // ~ 1/4: no jumps
  // Fig. 8 shape: lowest at rest, higher with one axis large, highest with both.
  const double u00 = s.surface(0, 0, 0, X), u30 = s.surface(0, 3, 0, X), u33 = s.surface(0, 3, 3, X);
  EXPECT_NEAR(u00 / kx, 0.535, 0.005);
  EXPECT_GT(u30, u00 + 0.4 * kx);
  EXPECT_GT(u33, u30 + 0.4 * kx);
  EXPECT_NEAR(u33 / kx, 1.48, 0.01);
  // Held beyond the outer centres.
  EXPECT_DOUBLE_EQ(s.surface(0, 50, -1e9, X), s.surface(0, 3, -3, X));
}

TEST(FuzzySupervisor, SurfaceSymmetricWhereTheRuleBaseIs) {
  const FuzzySupervisor s = make();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> a(-6, 6), e(-0.05, 0.05);
  for (int n = 0; n < 500; ++n) {
    const double ax = a(rng), ay = a(rng);
    const Eigen::Vector3d X(e(rng), 4 * e(rng), 20 * e(rng));
    const double u = s.surface(0, ax, ay, X);
    ASSERT_NEAR(s.surface(0, -ax, ay, X), u, 1e-9 * (1 + std::abs(u)));
    ASSERT_NEAR(s.surface(0, ax, -ay, X), u, 1e-9 * (1 + std::abs(u)));
    ASSERT_NEAR(s.surface(0, ay, ax, X), u, 1e-9 * (1 + std::abs(u)));  // same memberships on x and y
    ASSERT_NEAR(s.surface(0, ax, ay, -X), -u, 1e-9 * (1 + std::abs(u)));
    ASSERT_NEAR(s.surface(1, ax, ay, X), u, 1e-12 * (1 + std::abs(u)));
  }
  // An asymmetric rule base is not mirrored: (Positive, Zero) scaled up breaks a_x -> -a_x.
  FuzzySupervisorParams p;
  p.rule_scale[2][1] = 2.0;
  const FuzzySupervisor t = make(p);
  const Eigen::Vector3d X(0.01, 0, 0);
  EXPECT_GT(t.surface(0, 2.0, 0.0, X) - t.surface(0, -2.0, 0.0, X), 0.3 * t.lqr_gain().dot(X));
}

TEST(FuzzySupervisor, AllScalesOneIsTheCrispLqr) {
  FuzzySupervisorParams p;
  for (auto& row : p.rule_scale) row = {1.0, 1.0, 1.0};
  p.x.sigma = {0.7, 2.0, 1.1};  // any memberships
  p.y.centre = {-1.0, 0.5, 4.0};
  const FuzzySupervisor s = make(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> a(-10, 10), e(-0.05, 0.05);
  for (int n = 0; n < 500; ++n) {
    const Eigen::Vector3d ex(e(rng), 4 * e(rng), 20 * e(rng)), ey(e(rng), 4 * e(rng), 20 * e(rng));
    const auto o = s.evaluate(a(rng), a(rng), ex, ey);
    const Eigen::Vector2d c = s.crisp(ex, ey);
    ASSERT_NEAR(o.u_s.x(), c.x(), 1e-12 * (1 + std::abs(c.x())));
    ASSERT_NEAR(o.u_s.y(), c.y(), 1e-12 * (1 + std::abs(c.y())));
    ASSERT_NEAR(c.x(), s.lqr_gain().dot(ex), 1e-12 * (1 + std::abs(c.x())));
  }
}

TEST(FuzzySupervisor, FarInputsAndNonFiniteInputs) {
  // Narrow sets: between the centres every Gaussian underflows (exp(-22500) = 0), so the plain
  // phi_j / sum phi would be 0/0; the weights still sum to one and pick the nearest rule.
  FuzzySupervisorParams p;
  p.x.sigma = p.y.sigma = {0.01, 0.01, 0.01};
  const FuzzySupervisor s = make(p);
  EXPECT_EQ(s.membership(0, FuzzyTerm::Zero, 1.4) * s.membership(1, FuzzyTerm::Zero, 1.4), 0.0);
  auto w = s.weights(1.4, -1.6);
  double sum = 0;
  for (double v : w) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  EXPECT_NEAR(w[3 * 1 + 0], 1.0, 1e-12);  // a_x nearest Zero, a_y nearest Negative
  w = s.weights(1e300, -1e300);
  EXPECT_NEAR(w[3 * 2 + 0], 1.0, 1e-12);
  const FuzzySupervisor d = make();
  const auto o = d.evaluate(std::numeric_limits<double>::quiet_NaN(), 0.0, Eigen::Vector3d(0.01, 0, 0),
                            Eigen::Vector3d::Zero());
  EXPECT_FALSE(o.valid);
  EXPECT_EQ(o.u_s.norm(), 0.0);
  EXPECT_EQ(o.weights[4], 1.0);
  const auto o2 = d.evaluate(0.0, 0.0, Eigen::Vector3d(INFINITY, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(o2.valid);
  EXPECT_EQ(o2.u_s.norm(), 0.0);
  EXPECT_EQ(d.crisp(Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero()).norm(), 0.0);
}

TEST(FuzzySupervisor, ContractsNameTheParameter) {
  // by_validate: validate() already refuses it (the spectral-radius check needs the gain).
  auto expect_error = [](const FuzzySupervisorParams& p, const std::string& key, bool by_validate = true) {
    auto s = FuzzySupervisor::create(p);
    ASSERT_FALSE(s) << key;
    EXPECT_NE(s.error().find(key), std::string::npos) << s.error();
    EXPECT_EQ(validate(p).empty(), !by_validate) << key;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FuzzySupervisorParams p;
  p.x.sigma[1] = 0.0;
  expect_error(p, "fuzzy.x.sigma[1]");
  p = {};
  p.y.sigma[0] = -1.0;
  expect_error(p, "fuzzy.y.sigma[0]");
  p = {};
  p.y.centre[2] = nan;
  expect_error(p, "fuzzy.y.centre[2]");
  p = {};
  p.x.centre[0] = INFINITY;
  expect_error(p, "fuzzy.x.centre[0]");
  p = {};
  p.x.centre = {-1.0, 2.0, 1.0};
  expect_error(p, "fuzzy.x.centre must be strictly increasing");
  p = {};
  p.rule_scale[0][2] = -0.5;
  expect_error(p, "fuzzy.rule_scale[0][2]");
  p = {};
  p.rule_scale[2][2] = nan;
  expect_error(p, "fuzzy.rule_scale[2][2]");
  p = {};
  p.q[1] = -1.0;
  expect_error(p, "fuzzy.q[1]");
  p = {};
  p.q[2] = nan;
  expect_error(p, "fuzzy.q[2]");
  p = {};
  p.q[0] = 0.0;
  expect_error(p, "fuzzy.q[0]");
  p = {};
  p.r = 0.0;
  expect_error(p, "fuzzy.r");
  p = {};
  p.r = INFINITY;
  expect_error(p, "fuzzy.r");
  p = {};
  p.model.period = 0.0;
  expect_error(p, "fuzzy: cart-table: period");
  // Valid numbers but a rule gain that cannot hold the error: 0.1 K leaves a pole outside.
  p = {};
  p.rule_scale[1][1] = 0.1;
  expect_error(p, "fuzzy.rule_scale[1][1] = 0.1:", false);
  expect_error(p, "spectral radius 1.009", false);
  // 0 (rule switched off) is allowed.
  p = {};
  p.rule_scale[1][1] = 0.0;
  EXPECT_TRUE(FuzzySupervisor::create(p));
}
