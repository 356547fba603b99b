#include "darwin/controller/dare.hpp"

#include <cmath>
#include <string>

namespace darwin::controller {
namespace {

bool all_finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

bool symmetric(const Eigen::MatrixXd& m) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale;
}

Eigen::MatrixXd gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& R,
                     const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  return S.ldlt().solve(B.transpose() * P * A);
}

// One Hewer step: given P, form K and solve the Stein equation P = Ac'P Ac + Q + K'RK exactly
// (Kronecker form; fine for the 4x4 preview problem).
bool newton_step(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                 const Eigen::MatrixXd& R, Eigen::MatrixXd& P) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd K = gain(A, B, R, P);
  const Eigen::MatrixXd Ac = A - B * K;
  const Eigen::MatrixXd rhs = Q + K.transpose() * R * K;
  const Eigen::MatrixXd AcT = Ac.transpose();
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n * n, n * n);
  // vec(Ac' P Ac) = (Ac' (x) Ac') vec(P) with column-major vec.
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) M.block(i * n, j * n, n, n) -= Ac(j, i) * AcT;
  const Eigen::VectorXd vecP =
      M.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), n * n));
  if (!vecP.allFinite()) return false;
  Eigen::MatrixXd Pn = Eigen::Map<const Eigen::MatrixXd>(vecP.data(), n, n);
  P = 0.5 * (Pn + Pn.transpose());
  return true;
}

}  // namespace

double dare_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  const Eigen::MatrixXd BtPA = B.transpose() * P * A;
  const Eigen::MatrixXd res =
      A.transpose() * P * A - P - BtPA.transpose() * S.ldlt().solve(BtPA) + Q;
  const double np = P.norm();
  return np > 0 ? res.norm() / np : res.norm();
}

Result<DareSolution> solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                const DareOptions& options) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n == 0 || A.cols() != n) return Error{"DARE: A must be square and non-empty"};
  if (B.rows() != n || m == 0) return Error{"DARE: B must have as many rows as A and >= 1 column"};
  if (Q.rows() != n || Q.cols() != n) return Error{"DARE: Q must be n x n"};
  if (R.rows() != m || R.cols() != m) return Error{"DARE: R must be m x m"};
  if (!all_finite(A) || !all_finite(B) || !all_finite(Q) || !all_finite(R))
    return Error{"DARE: non-finite entries"};
  if (!symmetric(Q) || !symmetric(R)) return Error{"DARE: Q and R must be symmetric"};
  Eigen::LLT<Eigen::MatrixXd> Rllt(R);
  if (Rllt.info() != Eigen::Success) return Error{"DARE: R must be positive definite"};
  if (options.max_iterations <= 0) return Error{"DARE: max_iterations must be positive"};

  // SDA: A_k -> 0, G_k -> dual solution, H_k -> P.
  Eigen::MatrixXd Ak = A;
  Eigen::MatrixXd Gk = B * Rllt.solve(B.transpose());
  Gk = 0.5 * (Gk + Gk.transpose());
  Eigen::MatrixXd Hk = Q;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  int it = 0;
  bool converged = false;
  for (; it < options.max_iterations; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> W(I + Gk * Hk);
    const Eigen::MatrixXd WA = W.solve(Ak);
    const Eigen::MatrixXd WG = W.solve(Gk);
    const Eigen::MatrixXd Hn = Hk + Ak.transpose() * Hk * WA;
    Eigen::MatrixXd Gn = Gk + Ak * WG * Ak.transpose();
    Ak = Ak * WA;
    Gk = 0.5 * (Gn + Gn.transpose());
    const double change = (Hn - Hk).norm();
    Hk = 0.5 * (Hn + Hn.transpose());
    if (!Hk.allFinite()) return Error{"DARE: SDA diverged (is (A,B) stabilisable?)"};
    if (change <= options.tolerance * Hk.norm()) {
      converged = true;
      ++it;
      break;
    }
  }
  if (!converged && Ak.norm() > 1e-6)
    return Error{"DARE: SDA did not converge in " + std::to_string(options.max_iterations) +
                 " doublings"};

  Eigen::MatrixXd P = Hk;
  double res = dare_relative_residual(A, B, Q, R, P);
  if (n <= 16) {
    for (int k = 0; k < options.newton_steps; ++k) {
      Eigen::MatrixXd Pn = P;
      if (!newton_step(A, B, Q, R, Pn)) break;
      const double rn = dare_relative_residual(A, B, Q, R, Pn);
      if (!(rn < res)) break;  // keep the best
      P = Pn;
      res = rn;
    }
  }
  if (!std::isfinite(res)) return Error{"DARE: solution is not finite"};
  DareSolution sol;
  sol.P = P;
  sol.K = gain(A, B, R, P);
  sol.relative_residual = res;
  sol.iterations = it;
  return sol;
}

}  // namespace darwin::controller
