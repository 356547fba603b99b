#pragma once
// Supervisory fuzzy controller (paper section 3, eq. 12): a Takagi-Sugeno blend of nine state
// feedback gains on the COM error, scheduled by the trunk's horizontal acceleration.
//
// Inputs per period: the trunk acceleration a_x, a_y (m/s^2, walk frame, gravity removed) and, per
// axis, the COM error X = [c - c_ref, cdot - cdot_ref, cddot - cddot_ref] (measured minus planned).
//
// Memberships: three Gaussians per acceleration axis (Negative, Zero, Positive), written as in the
// paper, mu(a) = exp(-((a - c) / sigma)^2). Rule j = (a_x term i, a_y term l), j = 3 i + l, fires
// with phi_j = mu_i^x(a_x) mu_l^y(a_y); the weights are normalised, w_j = phi_j / sum phi, and
//
//   u_s = sum_j w_j G_j X            (per axis, COM jerk in m/s^3)
//
// enters the preview control law as u = ... - u_s (preview_control.hpp), so a positive gain opposes
// the error. The rule gains are G_j = scale_j K, K the crisp LQR gain of the error dynamics of the
// cart-table model: the triple integrator X(k+1) = A X(k) + B v(k) with the correction jerk
// v = -K X, cost sum X'QX + R v^2, from solve_dare. K alone is the "crisp" balance mode, u_s = K X.
//
// Far from the centres the Gaussians underflow and sum phi -> 0. The weights are computed in the
// log domain (each axis normalised by its largest membership first), which is exactly
// phi_j / sum phi wherever that is representable and never divides by zero; in addition each
// acceleration is clamped to [centre Negative, centre Positive] of its axis, so beyond the outer
// centres the output is held at its value there (the outermost rule dominates; a 20 m/s^2 spike
// asks for no more than the outer rule's gain). Non-finite inputs give u_s = 0 and valid = false.
//
// evaluate() and friends use fixed-size Eigen types only: no allocation, no exceptions.
#include <Eigen/Dense>
#include <array>
#include <string>

#include "darwin/controller/cart_table.hpp"
#include "darwin/controller/result.hpp"

namespace darwin::controller {

enum class FuzzyTerm { Negative = 0, Zero = 1, Positive = 2 };
inline constexpr int kFuzzyTerms = 3;
inline constexpr int kFuzzyRules = 9;  // rule j = 3 * (a_x term) + (a_y term)

// Three Gaussians of one acceleration axis, indexed by FuzzyTerm.
struct FuzzyMemberships {
  // Walking on the cart-table model with the default gait (z_c 0.20 m, T_ss 0.4 s, T_ds 0.1 s)
  // accelerates the COM up to 1.36 m/s^2 laterally and 1.25 m/s^2 forward (0.08 m steps, peak when
  // stopping; the first 50 ms of a start reach 4.5 m/s^2 sideways); the sole edge ~0.05 m from the COM holds at most g / z_c * 0.05 = 2.5 m/s^2. The outer
  // centres at +-3 m/s^2 put the crossover to "Zero" at +-1.5 m/s^2, above what walking produces.
  std::array<double, kFuzzyTerms> centre{-3.0, 0.0, 3.0};  // m/s^2, strictly increasing
  std::array<double, kFuzzyTerms> sigma{1.5, 1.5, 1.5};    // m/s^2, > 0
};

struct FuzzySupervisorParams {
  CartTableParams model;  // period T of the error dynamics (z_c, g are validated, not used)
  FuzzyMemberships x, y;  // a_x and a_y
  // rule_scale[a_x term][a_y term]: G_j = scale K. Half gain while the trunk accelerates as in
  // normal walking (Zero, Zero), full gain when one axis is large, 1.5 K when both are. Each >= 0.
  std::array<std::array<double, kFuzzyTerms>, kFuzzyTerms> rule_scale{
      {{1.5, 1.0, 1.5}, {1.0, 0.5, 1.0}, {1.5, 1.0, 1.5}}};
  // LQR weights on [e, edot, eddot] and on the correction jerk. q[0] must be > 0 (an unweighted
  // position error would be left drifting); q/r = 1e6 gives a ~10 rad/s error bandwidth (the
  // continuous triple integrator's Butterworth radius (q0/r)^(1/6)), the preview's Q/R ratio too.
  std::array<double, 3> q{1.0, 0.0, 0.0};
  double r = 1e-6;
};

// Empty when valid; otherwise names the parameter (fuzzy.x.sigma[1], fuzzy.rule_scale[0][2], ...).
std::string validate(const FuzzySupervisorParams& p);

struct FuzzyOutput {
  Eigen::Vector2d u_s = Eigen::Vector2d::Zero();  // (x, y) COM jerk, m/s^3
  std::array<double, kFuzzyRules> weights{};      // w_j, sum 1 (for logging)
  bool valid = false;                             // false: a non-finite input, u_s = 0
};

class FuzzySupervisor {
 public:
  // Rejects invalid parameters (see validate()), a failed/inaccurate DARE, or a rule scale whose
  // gain does not stabilise the error dynamics (closed-loop spectral radius >= 1 for scale > 0).
  static Result<FuzzySupervisor> create(const FuzzySupervisorParams& params);

  const FuzzySupervisorParams& params() const { return params_; }
  const CartTableModel& model() const { return model_; }

  // Crisp LQR gain K on [e, edot, eddot] (same for both axes), its DARE solution and residual.
  const Eigen::RowVector3d& lqr_gain() const { return k_; }
  const Eigen::Matrix3d& lqr_cost() const { return p_; }
  double dare_residual() const { return dare_residual_; }
  // Spectral radius of A - s B K (s = 1: the crisp closed loop).
  double closed_loop_spectral_radius(double scale = 1.0) const;

  // Gain row of rule j (0..8) for axis 0 (x) or 1 (y).
  Eigen::RowVector3d rule_gain(int /*axis: same K both*/, int rule) const { return params_.rule_scale[rule / 3][rule % 3] * k_; }

  // Raw Gaussian membership of axis 0 (a_x) or 1 (a_y), no clamping.
  double membership(int axis, FuzzyTerm term, double a) const noexcept;
  // The nine normalised weights (input clamping and log-domain normalisation as above). Non-finite
  // input: all weight on rule (Zero, Zero).
  std::array<double, kFuzzyRules> weights(double a_x, double a_y) const noexcept;

  // u_s for both axes.
  FuzzyOutput evaluate(double a_x, double a_y, const Eigen::Vector3d& error_x,
                       const Eigen::Vector3d& error_y) const noexcept;
  // One axis of the output surface, u_s(a_x, a_y) for a fixed error X (paper Fig. 8).
  double surface(int axis, double a_x, double a_y, const Eigen::Vector3d& error) const noexcept;
  // Crisp mode: u_s = K X per axis (0 for non-finite X).
  Eigen::Vector2d crisp(const Eigen::Vector3d& error_x, const Eigen::Vector3d& error_y) const noexcept;

 private:
  FuzzySupervisorParams params_;
  CartTableModel model_;
  Eigen::RowVector3d k_ = Eigen::RowVector3d::Zero();
  Eigen::Matrix3d p_ = Eigen::Matrix3d::Zero();
  double dare_residual_ = 0;
};

// Human-readable report: memberships, rule scales, Q, R, K, closed-loop spectral radius per
// distinct rule scale, DARE residual (for --print-gains).
std::string format_fuzzy_supervisor(const FuzzySupervisor& s);

}  // namespace darwin::controller
