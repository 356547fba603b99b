#include "darwin/experiment/run_table.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace darwin::experiment {

const std::vector<double>& Table::col(const std::string& name) const {
  const auto it = columns.find(name);
  if (it == columns.end()) throw std::runtime_error("no column " + name);
  return it->second;
}

Table read_csv(const std::filesystem::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  // Leading '#' lines are comments (e.g. the parameters darwin-walk --print-csv states first).
  do {
    if (!std::getline(in, line)) return t;
  } while (!line.empty() && line[0] == '#');
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string cell; i < names.size(); ++i) {
      if (!std::getline(ls, cell, ',')) cell.clear();
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      t.columns[names[i]].push_back(end != cell.c_str() ? v : std::nan(""));
    }
    ++t.rows;
  }
  return t;
}

Progress progress(const Table& truth) {
  const auto &x = truth.col("base_x"), &y = truth.col("base_y"), &yaw = truth.col("yaw");
  if (x.empty()) return {};
  double turned = 0;
  for (std::size_t i = 1; i < yaw.size(); ++i) turned += std::remainder(yaw[i] - yaw[i - 1], 2 * std::numbers::pi);
  const auto [forward, left] = in_heading_frame(x.back(), y.back(), x.front(), y.front(), yaw.front());
  return {forward, left, turned};
}

bool fell(const Table& truth) {
  for (double f : truth.col("fallen"))
    if (f == 1.0) return true;
  return false;
}

std::pair<double, double> ankle_point_from_sole(double sole_x, double sole_y, double sole_yaw, int foot,
                                                const SoleGeometry& sole) {
  const double back = sole.centre_back_m, outward = foot == 0 ? sole.centre_outward_m : -sole.centre_outward_m;
  // sole = ankle + R(yaw) (-back, outward)
  return {sole_x - (std::cos(sole_yaw) * -back - std::sin(sole_yaw) * outward),
          sole_y - (std::sin(sole_yaw) * -back + std::cos(sole_yaw) * outward)};
}

TrackingError foot_relative_tracking(const Table& truth, const Table& controller, double period_s, double from_t,
                                     double to_t, const SoleGeometry& sole) {
  TrackingError out;
  const auto &tr = controller.col("t_run"), &phase = controller.col("phase");
  const auto &rx = controller.col("zmp_ref_x"), &ry = controller.col("zmp_ref_y");
  const auto &tt = truth.col("t"), &px = truth.col("cop_x"), &py = truth.col("cop_y");
  const auto &fl = truth.col("force_l"), &fr = truth.col("force_r");
  if (tr.empty() || tt.empty()) return out;
  struct Foot {
    const std::vector<double>&x, &y, &z, &yaw;
  };
  const Foot plan[2] = {{controller.col("foot_l_x"), controller.col("foot_l_y"), controller.col("foot_l_z"), controller.col("foot_l_yaw")},
                        {controller.col("foot_r_x"), controller.col("foot_r_y"), controller.col("foot_r_z"), controller.col("foot_r_yaw")}};
  const Foot real[2] = {{truth.col("sole_lx"), truth.col("sole_ly"), truth.col("sole_lz"), truth.col("sole_lyaw")},
                        {truth.col("sole_rx"), truth.col("sole_ry"), truth.col("sole_rz"), truth.col("sole_ryaw")}};
  double sum[2] = {0, 0};
  long n[2] = {0, 0};
  for (std::size_t k = 0; k < tr.size(); ++k) {
    if (phase[k] == 0 || tr[k] < from_t || tr[k] > to_t) continue;  // standing, or outside the window
    const auto at = std::lower_bound(tt.begin(), tt.end(), tr[k] + period_s - 1e-6) - tt.begin();
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(at), tt.size() - 1);
    if (std::isnan(px[i]) || fl[i] + fr[i] < 1.0) continue;  // no CoP without ground contact
    // Fraction s of the way from the left to the right foot where the support point lies.
    double s;
    const bool single = phase[k] == 2 && plan[0].z[k] != plan[1].z[k];
    if (single) {
      s = plan[0].z[k] < plan[1].z[k] ? 0.0 : 1.0;  // the lower planned foot is the stance foot
    } else {
      const double dx = plan[1].x[k] - plan[0].x[k], dy = plan[1].y[k] - plan[0].y[k], d2 = dx * dx + dy * dy;
      s = d2 > 1e-12 ? std::clamp(((rx[k] - plan[0].x[k]) * dx + (ry[k] - plan[0].y[k]) * dy) / d2, 0.0, 1.0) : 0.5;
    }
    auto lerp = [s](double a, double b) { return a + s * (b - a); };
    const double plan_x = lerp(plan[0].x[k], plan[1].x[k]), plan_y = lerp(plan[0].y[k], plan[1].y[k]);
    const auto ankle_l = ankle_point_from_sole(real[0].x[i], real[0].y[i], real[0].yaw[i], 0, sole);
    const auto ankle_r = ankle_point_from_sole(real[1].x[i], real[1].y[i], real[1].yaw[i], 1, sole);
    const double real_x = lerp(ankle_l.first, ankle_r.first), real_y = lerp(ankle_l.second, ankle_r.second);
    // Each offset in its own support frame (heading of the nearer foot), then compared.
    const int f = s < 0.5 ? 0 : 1;
    const auto cop = in_heading_frame(px[i], py[i], real_x, real_y, real[f].yaw[i]);
    const auto ref = in_heading_frame(rx[k], ry[k], plan_x, plan_y, plan[f].yaw[k]);
    sum[single] += std::pow(cop.first - ref.first, 2) + std::pow(cop.second - ref.second, 2);
    ++n[single];
  }
  out.samples = n[0] + n[1];
  out.single_support_samples = n[1];
  if (out.samples) out.rms_m = std::sqrt((sum[0] + sum[1]) / static_cast<double>(out.samples));
  if (n[1]) out.single_support_rms_m = std::sqrt(sum[1] / static_cast<double>(n[1]));
  if (n[0]) out.double_support_rms_m = std::sqrt(sum[0] / static_cast<double>(n[0]));
  return out;
}

double peak_com_jerk(const Table& truth, double from_t, double to_t) {
  const auto &t = truth.col("t"), &x = truth.col("com_x"), &y = truth.col("com_y");
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= from_t && t[i] <= to_t) rows.push_back(i);
  if (rows.size() < 9) return NAN;
  const std::size_t first = rows.front(), n = rows.size();
  const double h = (t[rows.back()] - t[first]) / static_cast<double>(n - 1);
  auto smooth = [&](const std::vector<double>& v) {
    std::vector<double> s(n, NAN);
    for (std::size_t i = 2; i + 2 < n; ++i) {
      double sum = 0;
      for (std::size_t j = i - 2; j <= i + 2; ++j) sum += v[first + j];
      s[i] = sum / 5;
    }
    return s;
  };
  const auto sx = smooth(x), sy = smooth(y);
  double peak = 0;
  for (std::size_t i = 4; i + 4 < n; ++i) {
    auto jerk = [&](const std::vector<double>& s) { return (s[i + 2] - 2 * s[i + 1] + 2 * s[i - 1] - s[i - 2]) / (2 * h * h * h); };
    peak = std::max(peak, std::hypot(jerk(sx), jerk(sy)));
  }
  return peak;
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

TouchdownTiming touchdown_timing(const Table& truth, const Table& controller, double threshold_n, double period_s) {
  TouchdownTiming out;
  const auto &tr = controller.col("t_run"), &phase = controller.col("phase");
  const auto &zl = controller.col("foot_l_z"), &zr = controller.col("foot_r_z");
  const auto& tt = truth.col("t");
  const std::vector<double>* force[2] = {&truth.col("force_l"), &truth.col("force_r")};
  const std::vector<double>* pitch[2] = {&truth.col("sole_lpitch"), &truth.col("sole_rpitch")};
  const std::vector<double>* roll[2] = {&truth.col("sole_lroll"), &truth.col("sole_rroll")};
  const std::size_t n = tr.size();
  auto truth_row = [&](double t) {  // first ground-truth row at or after t
    return static_cast<std::size_t>(std::lower_bound(tt.begin(), tt.end(), t - 1e-6) - tt.begin());
  };
  for (std::size_t k = 0; k < n;) {
    if (phase[k] != 2) {
      ++k;
      continue;
    }
    const std::size_t first = k;
    while (k < n && phase[k] == 2) ++k;
    if (k >= n) break;  // the log ends in single support
    const std::size_t mid = (first + k) / 2;
    Touchdown d;
    d.foot = zl[mid] > zr[mid] ? 0 : 1;
    d.planned_t = tr[k] + period_s;
    std::size_t next = k;  // the next single support, or the end of the log
    while (next < n && phase[next] != 2) ++next;
    const double until = next < n ? tr[next] : INFINITY;  // the row paired with the last double-support period
    for (std::size_t i = truth_row(tr[mid] + period_s); i < tt.size() && tt[i] <= until + 1e-6; ++i)
      if ((*force[d.foot])[i] > threshold_n) {
        d.actual_t = tt[i], d.dt_s = tt[i] - d.planned_t;
        d.pitch_rad = (*pitch[d.foot])[i], d.roll_rad = (*roll[d.foot])[i];
        break;
      }
    if (std::isnan(d.actual_t)) ++out.missed;
    else out.steps.push_back(d);
  }
  if (!out.steps.empty()) {
    std::vector<double> dt, p;
    for (const auto& d : out.steps) dt.push_back(d.dt_s), p.push_back(d.pitch_rad);
    out.median_dt_s = median(dt), out.median_pitch_rad = median(p);
    out.min_dt_s = *std::min_element(dt.begin(), dt.end()), out.max_dt_s = *std::max_element(dt.begin(), dt.end());
    out.min_pitch_rad = *std::min_element(p.begin(), p.end()), out.max_pitch_rad = *std::max_element(p.begin(), p.end());
  }
  return out;
}

}  // namespace darwin::experiment
