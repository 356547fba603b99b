#include "darwin/controller/fuzzy_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "darwin/controller/dare.hpp"

namespace darwin::controller {

namespace {

const char* kTermName[kFuzzyTerms] = {"negative", "zero", "positive"};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string validate_axis(const FuzzyMemberships& m, const char* axis) {
  const std::string base = std::string("fuzzy.") + axis;
  for (int i = 0; i < kFuzzyTerms; ++i) {
    std::string idx = "[";  // appended piecewise: GCC 12 warns (-Wrestrict) on the chained operator+
    idx += std::to_string(i);
    idx += "] (";
    idx += kTermName[i];
    idx += ")";
    if (!std::isfinite(m.centre[i])) return base + ".centre" + idx + " must be finite";
    if (!std::isfinite(m.sigma[i]) || m.sigma[i] <= 0)
      return base + ".sigma" + idx + " must be positive and finite";
  }
  if (!(m.centre[0] < m.centre[1] && m.centre[1] < m.centre[2]))
    return base + ".centre must be strictly increasing (negative < zero < positive)";
  return {};
}

// Normalised memberships of one axis: n_i = mu_i / sum mu, computed as exp(l_i - max l) / sum so it
// never underflows to 0/0. The input is held inside the outer centres.
std::array<double, kFuzzyTerms> normalised(const FuzzyMemberships& m, double a) noexcept {
  a = std::clamp(a, m.centre[0], m.centre[2]);
  std::array<double, kFuzzyTerms> l{};
  double top = -INFINITY;
  for (int i = 0; i < kFuzzyTerms; ++i) {
    const double z = (a - m.centre[i]) / m.sigma[i];
    l[i] = -z * z;
    top = std::max(top, l[i]);
  }
  double sum = 0;
  for (double& v : l) sum += (v = std::exp(v - top));  // the largest is exp(0) = 1, so sum >= 1
  for (double& v : l) v /= sum;
  return l;
}

}  // namespace

std::string validate(const FuzzySupervisorParams& p) {
  if (auto e = validate(p.model); !e.empty()) return "fuzzy: " + e;
  if (auto e = validate_axis(p.x, "x"); !e.empty()) return e;
  if (auto e = validate_axis(p.y, "y"); !e.empty()) return e;
  for (int i = 0; i < kFuzzyTerms; ++i)
    for (int l = 0; l < kFuzzyTerms; ++l) {
      const double s = p.rule_scale[i][l];
      if (!std::isfinite(s) || s < 0)
        return "fuzzy.rule_scale[" + std::to_string(i) + "][" + std::to_string(l) + "] (a_x " + kTermName[i] +
               ", a_y " + kTermName[l] + ") must be finite and >= 0";
    }
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(p.q[i]) || p.q[i] < 0)
      return "fuzzy.q[" + std::to_string(i) + "] must be finite and >= 0";
  if (!(p.q[0] > 0)) return "fuzzy.q[0] (COM position error weight) must be > 0, else the error drifts";
  if (!std::isfinite(p.r) || p.r <= 0) return "fuzzy.r must be positive and finite";
  return {};
}

Result<FuzzySupervisor> FuzzySupervisor::create(const FuzzySupervisorParams& params) {
  if (auto e = validate(params); !e.empty()) return Error{e};
  auto model = CartTableModel::create(params.model);
  if (!model) return Error{"fuzzy: " + model.error()};
  const Eigen::MatrixXd A = model->A, B = model->B;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(3, 3);
  for (int i = 0; i < 3; ++i) Q(i, i) = params.q[i];
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, params.r);
  auto dare = solve_dare(A, B, Q, R);
  if (!dare) return Error{"fuzzy: LQR of the COM error dynamics: " + dare.error()};
  if (!(dare->relative_residual <= 1e-8))
    return Error{"fuzzy: LQR of the COM error dynamics: DARE residual " + num(dare->relative_residual) +
                 " above 1e-8 (check fuzzy.q / fuzzy.r)"};
  FuzzySupervisor s;
  s.params_ = params;
  s.model_ = *model;
  s.k_ = dare->K.row(0);
  s.p_ = dare->P;
  s.dare_residual_ = dare->relative_residual;
  if (!(s.closed_loop_spectral_radius(1.0) < 1.0)) return Error{"fuzzy: the LQR gain does not stabilise the error dynamics"};
  for (int i = 0; i < kFuzzyTerms; ++i)
    for (int l = 0; l < kFuzzyTerms; ++l) {
      const double sc = params.rule_scale[i][l];
      if (sc > 0 && !(s.closed_loop_spectral_radius(sc) < 1.0))
        return Error{"fuzzy.rule_scale[" + std::to_string(i) + "][" + std::to_string(l) + "] = " + num(sc) +
                     ": scale * K does not stabilise the COM error dynamics (spectral radius " +
                     num(s.closed_loop_spectral_radius(sc)) + ")"};
    }
  return s;
}

double FuzzySupervisor::closed_loop_spectral_radius(double scale) const {
  const Eigen::Matrix3d Acl = model_.A - scale * model_.B * k_;
  return Eigen::EigenSolver<Eigen::Matrix3d>(Acl, false).eigenvalues().cwiseAbs().maxCoeff();
}

double FuzzySupervisor::membership(int axis, FuzzyTerm term, double a) const noexcept {
  const FuzzyMemberships& m = axis == 0 ? params_.x : params_.y;
  const int i = static_cast<int>(term);
  const double z = (a - m.centre[i]) / m.sigma[i];
  return std::exp(-z * z);
}

std::array<double, kFuzzyRules> FuzzySupervisor::weights(double a_x, double a_y) const noexcept {
  std::array<double, kFuzzyRules> w{};
  if (!std::isfinite(a_x) || !std::isfinite(a_y)) {
    w[3 * static_cast<int>(FuzzyTerm::Zero) + static_cast<int>(FuzzyTerm::Zero)] = 1.0;
    return w;
  }
  // phi_j / sum phi factorises: (mu_i^x mu_l^y) / (sum mu^x sum mu^y) = n_i^x n_l^y.
  const auto nx = normalised(params_.x, a_x), ny = normalised(params_.y, a_y);
  for (int i = 0; i < kFuzzyTerms; ++i)
    for (int l = 0; l < kFuzzyTerms; ++l) w[3 * i + l] = nx[i] * ny[l];
  return w;
}

FuzzyOutput FuzzySupervisor::evaluate(double a_x, double a_y, const Eigen::Vector3d& error_x,
                                      const Eigen::Vector3d& error_y) const noexcept {
  FuzzyOutput out;
  out.weights = weights(a_x, a_y);
  out.valid = std::isfinite(a_x) && std::isfinite(a_y) && error_x.allFinite() && error_y.allFinite();
  if (!out.valid) return out;
  double scale = 0;  // sum_j w_j scale_j: all rule gains are multiples of K
  for (int j = 0; j < kFuzzyRules; ++j) scale += out.weights[j] * params_.rule_scale[j / 3][j % 3];
  out.u_s = Eigen::Vector2d(scale * k_.dot(error_x), scale * k_.dot(error_y));
  return out;
}

double FuzzySupervisor::surface(int axis, double a_x, double a_y, const Eigen::Vector3d& error) const noexcept {
  const FuzzyOutput o = evaluate(a_x, a_y, error, error);
  return axis == 0 ? o.u_s.x() : o.u_s.y();
}

Eigen::Vector2d FuzzySupervisor::crisp(const Eigen::Vector3d& error_x, const Eigen::Vector3d& error_y) const noexcept {
  if (!error_x.allFinite() || !error_y.allFinite()) return Eigen::Vector2d::Zero();
  return Eigen::Vector2d(k_.dot(error_x), k_.dot(error_y));
}

std::string format_fuzzy_supervisor(const FuzzySupervisor& s) {
  const auto& p = s.params();
  std::string out;
  char buf[256];
  auto line = [&](const char* fmt, auto... v) {
    std::snprintf(buf, sizeof buf, fmt, v...);
    out += buf;
  };
  line("fuzzy supervisor: T = %.4g s, Q = diag(%.6g, %.6g, %.6g), R = %.6g\n", p.model.period, p.q[0], p.q[1],
       p.q[2], p.r);
  for (const auto& [name, m] : {std::pair{"a_x", p.x}, std::pair{"a_y", p.y}})
    line("  %s memberships (centre/sigma, m/s^2): N %.4g/%.4g  Z %.4g/%.4g  P %.4g/%.4g\n", name, m.centre[0],
         m.sigma[0], m.centre[1], m.sigma[1], m.centre[2], m.sigma[2]);
  line("  LQR K = [%.6g, %.6g, %.6g] (u_s = K X, m/s^3 per m, m/s, m/s^2), DARE residual %.3g\n", s.lqr_gain()[0],
       s.lqr_gain()[1], s.lqr_gain()[2], s.dare_residual());
  line("  rule scales (rows a_x N/Z/P, columns a_y N/Z/P):\n");
  for (int i = 0; i < kFuzzyTerms; ++i)
    line("    %8.4g %8.4g %8.4g\n", p.rule_scale[i][0], p.rule_scale[i][1], p.rule_scale[i][2]);
  std::set<double> scales;
  for (const auto& row : p.rule_scale)
    for (double v : row) scales.insert(v);
  for (double v : scales) line("  closed-loop spectral radius at scale %.4g: %.6f\n", v, s.closed_loop_spectral_radius(v));
  return out;
}

}  // namespace darwin::controller
