#pragma once
// When to push: the gait phases of the push benchmark, found in an undisturbed walk's controller log
// (a lockstep run is repeatable, so a pushed run is the same walk up to its push).
#include <string>
#include <vector>

#include "darwin/experiment/run_table.hpp"

namespace darwin::experiment {

struct PushPhase {
  std::string name;
  double controller_time = 0;  // darwin-walk's t_run (s) of the period at which the push begins
  bool standing = false;       // pushed in a standing run (no walk command), not in the walk
};

struct PhaseOptions {
  double standing_delay_s = 1.0;  // standing: this long after start-up has ended
  double paper_delay_s = 1.5;     // the paper's push: this long after the first single support begins
  double steady_after_s = 2.0;    // gait phases are taken from the first ones starting this long after the walk began
  double early = 0.2, mid = 0.5, late = 0.8;  // fractions of a single support
};

// Every phase, in this order: standing, double_support, ss_left_early, ss_left_mid, ss_left_late,
// ss_right_early, ss_right_mid, ss_right_late, paper. "ss_left" means the left foot is the stance foot
// (the lower planned foot). Needs columns t_run, phase (0 standing, 1 double, 2 single support),
// foot_l_z, foot_r_z. Empty with `error` set if the walk is too short to hold them all.
std::vector<PushPhase> find_push_phases(const Table& controller, const PhaseOptions& options, std::string& error);

std::vector<std::string> push_phase_names();

}  // namespace darwin::experiment
