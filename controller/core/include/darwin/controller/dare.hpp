#pragma once
// Discrete algebraic Riccati equation
//   A'PA - P - A'PB (R + B'PB)^-1 B'PA + Q = 0
// solved by the structured doubling algorithm (SDA, Chu/Fan/Lin 2005), then polished by Newton
// (Hewer) steps on small systems. Construction-time code: allocates, returns errors as Result.
#include <Eigen/Dense>

#include "darwin/controller/result.hpp"

namespace darwin::controller {

struct DareOptions {
  int max_iterations = 60;        // SDA converges quadratically; 60 doublings is ~2^60 steps
  double tolerance = 1e-15;       // relative change of P between doublings
  int newton_steps = 2;           // Hewer refinement steps (only for n <= 16)
};

struct DareSolution {
  Eigen::MatrixXd P;              // stabilising solution, symmetric PSD
  Eigen::MatrixXd K;              // (R + B'PB)^-1 B'PA, so that u = -K x
  double relative_residual = 0;   // ||A'PA - P - A'PB(R+B'PB)^-1 B'PA + Q||_F / ||P||_F
  int iterations = 0;             // SDA doublings used
};

// Relative residual of a candidate P (Frobenius norms).
double dare_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& P);

// Fails on mismatched sizes, non-finite input, asymmetric Q/R, R not positive definite, or no
// convergence (e.g. (A,B) not stabilisable).
Result<DareSolution> solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                const DareOptions& options = {});

}  // namespace darwin::controller
