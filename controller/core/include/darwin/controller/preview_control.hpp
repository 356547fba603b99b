#pragma once
// Integral-type ZMP preview control (Katayama 1985, Kajita 2003), one instance serves both axes.
//
// Design model: the Katayama incremental system with state [e(k); x(k) - x(k-1)], e = C x - p_ref,
// input u(k) - u(k-1), cost sum Q e^2 + R du^2, solved with the in-process DARE. Summed back to
// positional form this is the control law of paper eq. 11 (with "F e(k)" read as the integral term):
//
//   u(k) = -Gi * sum_{i<=k} e(i) - Gx * x(k) - sum_{l=1..N} Gp(l) * p_ref(k+l) - u_s(k)
//
// u is the COM jerk. u_s is the supervisory (fuzzy) term, zero by default, with the paper's sign.
#include <Eigen/Dense>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "darwin/controller/cart_table.hpp"
#include "darwin/controller/result.hpp"

namespace darwin::controller {

struct PreviewParams {
  CartTableParams model;
  double horizon = 1.6;     // preview time N*T in seconds (N = round(horizon / T))
  double q_error = 1.0;     // weight on the ZMP error e
  double r_input = 1e-6;    // weight on the jerk increment
};

struct PreviewGains {
  PreviewParams params;
  int horizon_steps = 0;          // N
  double gi = 0;                  // integral gain on sum of ZMP errors
  Eigen::RowVector3d gx;          // state feedback on [x, xdot, xddot]
  std::vector<double> gp;         // gp[l-1] = Gp(l), l = 1..N (paper H_l, Fig. 5)
  Eigen::Matrix4d P;              // DARE solution of the augmented problem
  double dare_residual = 0;       // relative residual of P
  int dare_iterations = 0;
};

// Human-readable report: parameters, Gi, Gx, the first and last preview gains, their sum,
// and the DARE residual. `preview_rows` preview gains are listed (evenly spaced).
std::string format_gains(const PreviewGains& gains, int preview_rows = 10);

struct PreviewAxisState {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // [COM position, velocity, acceleration]
  double error_sum = 0;                         // sum of ZMP errors up to the previous tick
};

struct PreviewStep {
  double jerk = 0;       // u(k)
  double zmp = 0;        // C x(k), model ZMP at tick k (before the update)
  double zmp_error = 0;  // C x(k) - p_ref(k)
};

class PreviewController {
 public:
  // Rejects invalid model parameters, horizon < T (N = 0), q_error <= 0, r_input <= 0, or a
  // failed/inaccurate DARE (relative residual above 1e-8).
  static Result<PreviewController> create(const PreviewParams& params);

  const PreviewGains& gains() const { return gains_; }
  const CartTableModel& model() const { return model_; }
  int horizon_steps() const { return gains_.horizon_steps; }

  // COM at rest above `position`, with the integral state set so that u = 0 for a constant
  // reference there (the truncated preview sum leaves a tiny offset otherwise).
  PreviewAxisState rest_state(double position) const;

  // One tick: ref[j] = p_ref(k + j) for j = 0..N (ref.size() must be >= N + 1, otherwise
  // std::nullopt and the state is untouched). Advances state from k to k + 1.
  std::optional<PreviewStep> step(PreviewAxisState& state, std::span<const double> ref,
                                  double u_s = 0.0) const;

 private:
  CartTableModel model_;
  PreviewGains gains_;
  double gp_sum_ = 0;
};

}  // namespace darwin::controller
