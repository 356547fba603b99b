#include "darwin/experiment/bisection.hpp"

#include <cmath>

namespace darwin::experiment {

std::string check(const BisectionOptions& o) {
  if (!(o.minimum > 0) || !(o.maximum > o.minimum)) return "bisection: need 0 < minimum < maximum";
  if (!(o.start >= o.minimum && o.start <= o.maximum)) return "bisection: start must lie in [minimum, maximum]";
  if (!(o.growth > 1)) return "bisection: growth must be > 1";
  if (!(o.tolerance > 0 && o.tolerance < 1)) return "bisection: tolerance must be in (0, 1)";
  if (o.max_trials < 2) return "bisection: max_trials must be >= 2";
  return {};
}

BisectionResult bisect_threshold(const std::function<std::optional<bool>(double)>& survives, const BisectionOptions& o,
                                 const std::function<std::string()>& error_of) {
  BisectionResult r;
  if (auto err = check(o); !err.empty()) {
    r.error = err;
    return r;
  }
  auto trial = [&](double v) -> std::optional<bool> {
    ++r.trials;
    const auto s = survives(v);
    if (!s) r.error = error_of ? error_of() : "trial failed to run";
    else if (*s) r.survived = std::max(r.survived, v);
    else r.failed = r.failed == 0 ? v : std::min(r.failed, v);
    return s;
  };
  // Bracket: a survived value below a failed one.
  double v = o.start;
  for (;;) {
    const auto s = trial(v);
    if (!s) return r;
    if (r.survived > 0 && r.failed > 0) break;
    if (*s) {
      if (v >= o.maximum) { r.above_maximum = true; return r; }
      v = std::min(o.maximum, v * o.growth);
    } else {
      if (v <= o.minimum) { r.below_minimum = true; return r; }
      v = std::max(o.minimum, v / o.growth);
    }
    if (r.trials >= o.max_trials) return r;
  }
  // Bisect (geometric midpoint: thresholds span an order of magnitude across phases and modes).
  while (r.failed - r.survived > o.tolerance * r.survived && r.trials < o.max_trials) {
    if (!trial(std::sqrt(r.survived * r.failed))) return r;
  }
  return r;
}

}  // namespace darwin::experiment
