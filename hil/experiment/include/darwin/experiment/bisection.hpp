#pragma once
// The largest value a trial survives, by bracketing then bisection: how the push benchmark finds the
// largest impulse a controller survives. Assumes monotone outcomes (survives below a threshold, fails
// above it); a non-monotone trial only makes the bracket it reports less meaningful, never a hang.
#include <functional>
#include <optional>
#include <string>

namespace darwin::experiment {

struct BisectionOptions {
  double start = 1.0;       // first value tried
  double growth = 1.5;      // bracketing factor (> 1), up from a survived value or down from a failed one
  double minimum = 0.05;    // below this, "fails even at the minimum"
  double maximum = 8.0;     // above this, "survives even at the maximum"
  double tolerance = 0.05;  // stop when (failed - survived) <= tolerance * survived
  int max_trials = 40;
};

struct BisectionResult {
  double survived = 0;   // largest value survived (0 if none)
  double failed = 0;     // smallest value failed (0 if none failed)
  int trials = 0;
  bool below_minimum = false;  // failed at `minimum`
  bool above_maximum = false;  // survived at `maximum`
  std::string error;           // a trial could not be run: the bracket so far is kept
};

// Checked at construction of a sweep: start, growth, bounds and tolerance make sense. Empty if so.
std::string check(const BisectionOptions& o);

// `survives(v)`: true = survived, false = failed, nullopt = could not run (`error_of` says why).
BisectionResult bisect_threshold(const std::function<std::optional<bool>(double)>& survives, const BisectionOptions& o,
                                 const std::function<std::string()>& error_of = {});

}  // namespace darwin::experiment
