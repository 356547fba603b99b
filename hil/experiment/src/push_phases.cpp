#include "darwin/experiment/push_phases.hpp"

#include <optional>

namespace darwin::experiment {

namespace {
struct Interval {
  double begin = 0, end = 0;  // t_run of the first period and just past the last one
  bool left_stance = false;
};
}  // namespace

std::vector<std::string> push_phase_names() {
  return {"standing",      "double_support", "ss_left_early", "ss_left_mid", "ss_left_late",
          "ss_right_early", "ss_right_mid",  "ss_right_late", "paper"};
}

std::vector<PushPhase> find_push_phases(const Table& controller, const PhaseOptions& o, std::string& error) {
  for (const char* c : {"t_run", "phase", "foot_l_z", "foot_r_z"})
    if (!controller.has(c)) {
      error = std::string("controller log has no column ") + c;
      return {};
    }
  const auto &t = controller.col("t_run"), &phase = controller.col("phase");
  const auto &lz = controller.col("foot_l_z"), &rz = controller.col("foot_r_z");
  if (t.size() < 2) {
    error = "controller log has fewer than two rows";
    return {};
  }
  const double period = t[1] - t[0];
  std::vector<Interval> singles, doubles;
  std::optional<double> walk_start;
  for (std::size_t k = 0; k < t.size();) {
    const double p = phase[k];
    std::size_t e = k;
    while (e + 1 < t.size() && phase[e + 1] == p) ++e;
    if (p != 0 && !walk_start) walk_start = t[k];
    const std::size_t middle = (k + e) / 2;
    const Interval iv{t[k], t[e] + period, lz[middle] < rz[middle]};
    if (p == 2) singles.push_back(iv);
    if (p == 1) doubles.push_back(iv);
    k = e + 1;
  }
  if (!walk_start || singles.empty()) {
    error = "the reference walk never left double support";
    return {};
  }
  const double steady = *walk_start + o.steady_after_s;
  auto first = [&](const std::vector<Interval>& ivs, int stance) -> const Interval* {  // stance: -1 any, 1 left, 0 right
    for (const auto& iv : ivs)
      if (iv.begin >= steady && iv.end < t.back() && (stance < 0 || iv.left_stance == (stance == 1))) return &iv;
    return nullptr;
  };
  const Interval *ds = first(doubles, -1), *left = first(singles, 1), *right = first(singles, 0);
  if (!ds || !left || !right) {
    error = "the reference walk is too short: no double support and single support of each foot after the first " +
            std::to_string(o.steady_after_s) + " s";
    return {};
  }
  // Pushes start on a period boundary.
  auto on_period = [&](double x) { return t[0] + std::round((x - t[0]) / period) * period; };
  auto within = [&](const Interval& iv, double f) { return on_period(iv.begin + f * (iv.end - iv.begin)); };
  std::vector<PushPhase> out{{"standing", on_period(t[0] + o.standing_delay_s), true},
                             {"double_support", within(*ds, 0.5)},
                             {"ss_left_early", within(*left, o.early)},
                             {"ss_left_mid", within(*left, o.mid)},
                             {"ss_left_late", within(*left, o.late)},
                             {"ss_right_early", within(*right, o.early)},
                             {"ss_right_mid", within(*right, o.mid)},
                             {"ss_right_late", within(*right, o.late)},
                             {"paper", on_period(singles.front().begin + o.paper_delay_s)}};
  return out;
}

}  // namespace darwin::experiment
