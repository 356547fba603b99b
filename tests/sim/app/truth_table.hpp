#pragma once
// Reading darwin-sim's ground-truth CSV (and darwin-walk's log) in tests and benches: a file as numeric
// columns by name, the two verdicts every walking check starts from (how far, did it fall), and the
// foot-relative ZMP tracking error.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace darwin::sim::apptest {

// A CSV file as numeric columns by name (non-numeric cells read as NaN).
struct Table {
  std::map<std::string, std::vector<double>> columns;
  std::size_t rows = 0;
  const std::vector<double>& col(const std::string& name) const {
    const auto it = columns.find(name);
    if (it == columns.end()) throw std::runtime_error("no column " + name);
    return it->second;
  }
};

inline Table read_csv(const std::filesystem::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return t;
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

// The point (px, py) in the planar frame at (x, y) with heading yaw (world x/y rotated by -yaw).
inline std::pair<double, double> in_heading_frame(double px, double py, double x, double y, double yaw) {
  const double dx = px - x, dy = py - y;
  return {std::cos(yaw) * dx + std::sin(yaw) * dy, -std::sin(yaw) * dx + std::cos(yaw) * dy};
}

// Trunk displacement between the first and last ground-truth rows in the robot's initial heading
// frame, and the heading change, unwrapped. NaN without rows.
struct Progress {
  double forward = NAN, left = NAN, heading = NAN;
};
inline Progress progress(const Table& truth) {
  const auto &x = truth.col("base_x"), &y = truth.col("base_y"), &yaw = truth.col("yaw");
  if (x.empty()) return {};
  double turned = 0;
  for (std::size_t i = 1; i < yaw.size(); ++i) turned += std::remainder(yaw[i] - yaw[i - 1], 2 * std::numbers::pi);
  const auto [forward, left] = in_heading_frame(x.back(), y.back(), x.front(), y.front(), yaw.front());
  return {forward, left, turned};
}

inline bool fell(const Table& truth) {
  for (double f : truth.col("fallen"))
    if (f == 1.0) return true;
  return false;
}

// Foot-relative ZMP tracking error, the measure the walking benchmarks judge by: per walking period,
//   (true CoP - actual support point) - (ZMP reference - planned support point),
// expressed in the support foot's frame, so that the drift between where the robot is and where the
// plan thinks it is does not count as tracking error (report the common-frame figure beside it).
// The support point is the stance sole in single support; in double support it is interpolated between
// the two soles by the reference's progress from one planned foot to the other (the projection of the
// ZMP reference onto the line between the planned feet), with the same fraction applied to the actual
// soles. Inputs: darwin-sim's ground truth (t, cop_x/y, force_l/r, sole_l*/sole_r*) and darwin-walk's log
// (t_run, phase, zmp_ref_x/y, foot_l_*/foot_r_*); the ground-truth row taken is the one written after the
// period's bulk read (t_run + period). Periods without ground contact or standing are skipped.
struct TrackingError {
  double rms_m = NAN;                        // over all walking periods with contact
  double single_support_rms_m = NAN, double_support_rms_m = NAN;
  long samples = 0, single_support_samples = 0;
};

inline TrackingError foot_relative_tracking(const Table& truth, const Table& controller, double period_s = 0.01) {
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
    if (phase[k] == 0) continue;  // standing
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
    const double real_x = lerp(real[0].x[i], real[1].x[i]), real_y = lerp(real[0].y[i], real[1].y[i]);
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

}  // namespace darwin::sim::apptest
