#include "darwin/controller/preview_control.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "darwin/controller/dare.hpp"

namespace darwin::controller {

Result<PreviewController> PreviewController::create(const PreviewParams& p) {
  if (auto err = validate(p.model); !err.empty()) return Error{err};
  if (!std::isfinite(p.horizon) || p.horizon <= 0.0)
    return Error{"preview: horizon must be positive (got " + std::to_string(p.horizon) + " s)"};
  const long n_steps = std::lround(p.horizon / p.model.period);
  if (n_steps < 1)
    return Error{"preview: horizon " + std::to_string(p.horizon) +
                 " s is shorter than one period; N would be 0"};
  if (n_steps > 100000) return Error{"preview: horizon too long (N > 100000)"};
  if (!std::isfinite(p.q_error) || p.q_error <= 0.0)
    return Error{"preview: q_error must be positive"};
  if (!std::isfinite(p.r_input) || p.r_input <= 0.0)
    return Error{"preview: r_input must be positive"};

  auto model = CartTableModel::create(p.model);
  if (!model) return Error{model.error()};
  const auto& m = *model;

  // Augmented incremental system, state [e; dx], input du.
  Eigen::Matrix4d At = Eigen::Matrix4d::Zero();
  At(0, 0) = 1.0;
  At.block<1, 3>(0, 1) = m.C * m.A;
  At.block<3, 3>(1, 1) = m.A;
  Eigen::Vector4d Bt;
  Bt(0) = m.C * m.B;
  Bt.tail<3>() = m.B;
  Eigen::Matrix4d Qt = Eigen::Matrix4d::Zero();
  Qt(0, 0) = p.q_error;
  Eigen::Matrix<double, 1, 1> Rt;
  Rt(0, 0) = p.r_input;

  auto dare = solve_dare(At, Bt, Qt, Rt);
  if (!dare) return Error{"preview: " + dare.error()};
  if (!(dare->relative_residual < 1e-8))
    return Error{"preview: DARE residual too large (" + std::to_string(dare->relative_residual) +
                 ")"};

  PreviewController c;
  c.model_ = m;
  auto& g = c.gains_;
  g.params = p;
  g.horizon_steps = static_cast<int>(n_steps);
  g.P = dare->P;
  g.dare_residual = dare->relative_residual;
  g.dare_iterations = dare->iterations;
  const Eigen::Matrix4d& P = g.P;
  const double s = Rt(0, 0) + Bt.dot(P * Bt);
  const Eigen::RowVector4d K = (Bt.transpose() * P * At) / s;
  g.gi = K(0);
  g.gx = K.tail<3>();
  // Known future reference increments enter like a known disturbance -I dr(k+l); summing the
  // optimal response gives Gp(l) = -(R + B'PB)^-1 B' (Ac')^(l-1) P I, so Gp(1) = -Gi.
  const Eigen::Matrix4d AcT = (At - Bt * K).transpose();
  Eigen::Vector4d X = P.col(0);  // P * I, I = [1 0 0 0]'
  g.gp.resize(static_cast<std::size_t>(n_steps));
  for (long l = 0; l < n_steps; ++l) {
    g.gp[static_cast<std::size_t>(l)] = -Bt.dot(X) / s;
    X = AcT * X;
  }
  c.gp_sum_ = 0;
  for (double v : g.gp) c.gp_sum_ += v;
  return c;
}

PreviewAxisState PreviewController::rest_state(double position) const {
  PreviewAxisState s;
  s.x = Eigen::Vector3d(position, 0, 0);
  // u = -Gi*S - Gx0*p - sum(Gp)*p = 0  =>  S = -(Gx0 + sum Gp) p / Gi
  s.error_sum = -(gains_.gx(0) + gp_sum_) * position / gains_.gi;
  return s;
}

std::optional<PreviewStep> PreviewController::step(PreviewAxisState& st,
                                                   std::span<const double> ref,
                                                   double u_s) const {
  const std::size_t n = gains_.gp.size();
  if (ref.size() < n + 1) return std::nullopt;
  PreviewStep out;
  out.zmp = model_.zmp(st.x);
  out.zmp_error = out.zmp - ref[0];
  const double esum = st.error_sum + out.zmp_error;
  double preview = 0;
  for (std::size_t l = 0; l < n; ++l) preview += gains_.gp[l] * ref[l + 1];
  out.jerk = -gains_.gi * esum - gains_.gx.dot(st.x) - preview - u_s;
  st.error_sum = esum;
  st.x = model_.step(st.x, out.jerk);
  return out;
}

std::string format_gains(const PreviewGains& g, int preview_rows) {
  char buf[256];
  std::string s;
  const auto& p = g.params;
  std::snprintf(buf, sizeof buf,
                "preview control gains (Katayama integral type)\n"
                "  parameters: z_c = %.4f m, T = %.4f s, g = %.4f m/s^2, horizon = %.3f s (N = %d),"
                " Q = %g, R = %g\n",
                p.model.com_height, p.model.period, p.model.gravity, p.horizon, g.horizon_steps,
                p.q_error, p.r_input);
  s += buf;
  std::snprintf(buf, sizeof buf, "  Gi = %.6g\n  Gx = [%.6g, %.6g, %.6g]\n", g.gi, g.gx(0),
                g.gx(1), g.gx(2));
  s += buf;
  double sum = 0;
  for (double v : g.gp) sum += v;
  std::snprintf(buf, sizeof buf, "  sum Gp(l) = %.6g (-Gx[0] = %.6g)\n", sum, -g.gx(0));
  s += buf;
  std::snprintf(buf, sizeof buf, "  DARE: relative residual %.3g after %d doublings\n",
                g.dare_residual, g.dare_iterations);
  s += buf;
  const int n = g.horizon_steps;
  const int rows = std::max(1, std::min(preview_rows, n));
  s += "  preview gains (l, t = l*T, Gp(l)):\n";
  for (int r = 0; r < rows; ++r) {
    const int l = rows == 1 ? 1 : 1 + static_cast<int>(std::lround(double(r) * (n - 1) / (rows - 1)));
    std::snprintf(buf, sizeof buf, "    %5d  %7.3f s  %.6g\n", l, l * p.model.period,
                  g.gp[static_cast<std::size_t>(l - 1)]);
    s += buf;
  }
  return s;
}

}  // namespace darwin::controller
