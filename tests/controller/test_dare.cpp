// DARE solver: residual, known closed forms, an independent value-iteration cross-check.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "darwin/controller/dare.hpp"
#include "darwin/controller/preview_control.hpp"

using namespace darwin::controller;

namespace {

Eigen::MatrixXd m1(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

// Riccati difference equation iterated to a fixed point: slow but shares no code with SDA.
Eigen::MatrixXd value_iteration(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R, int iters) {
  Eigen::MatrixXd P = Q;
  for (int i = 0; i < iters; ++i) {
    const Eigen::MatrixXd S = R + B.transpose() * P * B;
    P = A.transpose() * P * A -
        A.transpose() * P * B * S.inverse() * B.transpose() * P * A + Q;
    P = 0.5 * (P + P.transpose());
  }
  return P;
}

// The augmented (Katayama) preview problem, built here independently of the library.
void preview_problem(double zc, double T, double g, Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  Eigen::Matrix3d a;
  a << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  Eigen::Vector3d b(T * T * T / 6, T * T / 2, T);
  Eigen::RowVector3d c(1, 0, -zc / g);
  A = Eigen::MatrixXd::Zero(4, 4);
  A(0, 0) = 1;
  A.block(0, 1, 1, 3) = c * a;
  A.block(1, 1, 3, 3) = a;
  B = Eigen::MatrixXd::Zero(4, 1);
  B(0, 0) = c * b;
  B.block(1, 0, 3, 1) = b;
}

}  // namespace

TEST(Dare, ScalarClosedForm) {
  // a = 2, b = q = r = 1: P^2 - 4P - 1 = 0, P = 2 + sqrt(5).
  auto s = solve_dare(m1(2), m1(1), m1(1), m1(1));
  ASSERT_TRUE(s) << s.error();
  EXPECT_NEAR(s->P(0, 0), 2 + std::sqrt(5.0), 1e-12);
  EXPECT_LT(s->relative_residual, 1e-12);
  EXPECT_LT(std::abs(2 - s->K(0, 0)), 1.0);  // closed loop stable
}

TEST(Dare, PreviewProblemResidualAndValueIteration) {
  Eigen::MatrixXd A, B;
  preview_problem(0.20, 0.01, 9.81, A, B);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(4, 4);
  Q(0, 0) = 1;
  const Eigen::MatrixXd R = m1(1e-6);
  auto s = solve_dare(A, B, Q, R);
  ASSERT_TRUE(s) << s.error();
  EXPECT_LT(s->relative_residual, 1e-9);
  EXPECT_LT(dare_relative_residual(A, B, Q, R, s->P), 1e-9);
  // P symmetric positive semidefinite.
  EXPECT_LT((s->P - s->P.transpose()).norm(), 1e-12 * s->P.norm());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s->P);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9 * s->P.norm());
  // Closed loop stable.
  const Eigen::MatrixXd Ac = A - B * s->K;
  EXPECT_LT(Ac.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  // Independent fixed point.
  const Eigen::MatrixXd Pv = value_iteration(A, B, Q, R, 20000);
  EXPECT_LT((Pv - s->P).norm() / s->P.norm(), 1e-6);
  // The library's preview controller reports the same quality.
  auto pc = PreviewController::create({});
  ASSERT_TRUE(pc) << pc.error();
  EXPECT_LT(pc->gains().dare_residual, 1e-9);
  EXPECT_LT((pc->gains().P - s->P).norm() / s->P.norm(), 1e-9);
}

TEST(Dare, RandomStabilisableSystems) {
  std::mt19937 rng(1234);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 5, m = 1 + trial % 2;
    Eigen::MatrixXd A(n, n), B(n, m), C(n, n);
    for (int i = 0; i < n * n; ++i) A.data()[i] = nd(rng) * 0.6;
    for (int i = 0; i < n * m; ++i) B.data()[i] = nd(rng);
    for (int i = 0; i < n * n; ++i) C.data()[i] = nd(rng);
    const Eigen::MatrixXd Q = C.transpose() * C + 1e-3 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m) * (0.1 + trial * 0.05);
    auto s = solve_dare(A, B, Q, R);
    ASSERT_TRUE(s) << "trial " << trial << ": " << s.error();
    EXPECT_LT(s->relative_residual, 1e-9) << "trial " << trial;
    EXPECT_LT((A - B * s->K).eigenvalues().cwiseAbs().maxCoeff(), 1.0) << "trial " << trial;
  }
}

TEST(Dare, RejectsBadInput) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(2, 1);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_FALSE(solve_dare(Eigen::MatrixXd::Ones(2, 3), B, Q, m1(1)));
  EXPECT_FALSE(solve_dare(A, Eigen::MatrixXd::Ones(3, 1), Q, m1(1)));
  auto neg = solve_dare(A, B, Q, m1(-1));
  ASSERT_FALSE(neg);
  EXPECT_NE(neg.error().find("positive definite"), std::string::npos);
  Eigen::MatrixXd Qn = Q;
  Qn(0, 1) = std::nan("");
  EXPECT_FALSE(solve_dare(A, B, Qn, m1(1)));
  Eigen::MatrixXd Qa = Q;
  Qa(0, 1) = 0.5;
  EXPECT_FALSE(solve_dare(A, B, Qa, m1(1)));  // not symmetric
}
