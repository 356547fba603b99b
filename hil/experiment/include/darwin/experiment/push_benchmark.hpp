#pragma once
// The push-recovery benchmark: for each balance mode, push direction and gait phase, the largest
// impulse (fixed duration and trunk point, force scaled) that darwin-walk survives on darwin-sim's ODE
// robot, by bisection; every mode measured by the same code in the same sweep, so ratios are fair.
// Judged only from the simulator's ground truth (fallen) and darwin-walk's exit code.
#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "darwin/experiment/bisection.hpp"
#include "darwin/experiment/push_phases.hpp"

namespace darwin::experiment {

struct PushBenchmarkConfig {
  std::string sim_exe, walk_exe;
  std::vector<std::string> modes{"preview", "gyro", "fuzzy", "lqr"};  // darwin-walk --balance values
  std::vector<std::string> directions{"+y", "-y", "+x", "-x"};        // world axes (= the start heading)
  std::vector<std::string> phases = push_phase_names();
  std::string walk_command = "0.1,0,0";                                  // VX,VY,WZ for darwin-walk --walk
  std::filesystem::path base_scenario;    // start pose and conditions (mass, slope); its pushes are replaced
  std::filesystem::path controller_config;  // darwin-walk --config, optional
  std::vector<std::string> sim_args, walk_args;  // passed through (e.g. --seed, --fsr)
  double push_duration_s = 0.1;
  std::array<double, 3> push_point_m{-0.05, 0.0, -0.08};  // in the trunk frame
  double survive_s = 4.0;        // no fall for this long after the push ends = survived
  double metrics_window_s = 2.0;  // tracking RMS and peak COM jerk over this long after the push begins
  double compare_impulse_Ns = 0.8;  // every mode at this impulse, the paper's time, +y and -y
  double reference_walk_s = 8.0;  // the undisturbed walk the phases are read from
  BisectionOptions bisection;
  PhaseOptions phase_options;
  std::filesystem::path work_dir;   // run directories (removed after each run unless keep_runs)
  std::filesystem::path cache_dir;  // empty: no cache
  int jobs = 1;                     // darwin-sim / darwin-walk pairs at once
  bool keep_runs = false;
  bool measure_cells = true;        // false: only the reference walks and the comparisons (a job of a split sweep)
};

// Empty if the configuration can be run; else one line saying what is wrong.
std::string check(const PushBenchmarkConfig& c);

struct PushRun {
  bool ran = false;       // false: `error` says why (the run could not be judged)
  bool survived = false;
  double tracking_rms_m = NAN;  // foot-relative, over the metrics window (walking runs)
  double peak_com_jerk = NAN;   // m/s^3, ground truth, over the metrics window
  bool cached = false;
  std::string error;
};

struct PushCell {
  std::string mode, direction, phase;
  double push_time_s = 0;  // simulated time the push begins
  BisectionResult threshold;  // impulses in N*s
  PushRun at_threshold;       // the run at threshold.survived (its metrics)
};

struct ModeReference {
  std::string mode;
  double tracking_rms_m = NAN, single_support_rms_m = NAN, double_support_rms_m = NAN;  // undisturbed walk
  bool fell = false;
  std::string error;
};

struct ComparisonRun {
  std::string mode, direction;
  PushRun run;  // at compare_impulse_Ns, the paper's time
};

struct PushBenchmarkResult {
  std::vector<ModeReference> references;
  std::vector<PushCell> cells;
  std::vector<ComparisonRun> comparisons;
  int runs_executed = 0, runs_cached = 0;
  double wall_s = 0;  // the sweep's wall time
  std::string error;  // the sweep could not start (phases not found, bad config)
};

// Runs the sweep (`progress` gets one line per finished cell). Cells run `jobs` at a time.
PushBenchmarkResult run_push_benchmark(const PushBenchmarkConfig& c,
                                       const std::function<void(const std::string&)>& progress = {});

// The result as CSV (one row per cell) and as Markdown tables (one per direction: phases × modes).
std::string cells_csv(const PushBenchmarkResult& r);
std::string references_csv(const PushBenchmarkResult& r);
std::string comparisons_csv(const PushBenchmarkResult& r);
// Writes push_thresholds.csv, push_references.csv, push_comparisons.csv, push_summary.md and
// push_thresholds.png into `dir` (each written whole, then renamed). Empty on success; a missing plot
// (gnuplot) is reported in `warning` only.
std::string write_push_results(const PushBenchmarkConfig& c, const PushBenchmarkResult& r, const std::filesystem::path& dir,
                               std::string& warning);
// Appends the three CSVs a sweep wrote into `dir` to `into` (cells, references, comparisons). False
// with `error` if a file is missing or malformed.
bool read_push_results(const std::filesystem::path& dir, PushBenchmarkResult& into, std::string& error);
// The parts of a split sweep as one result: cells in the grid's order (a cell no job measured carries
// the error "not measured"), one reference per mode, comparisons in mode order.
PushBenchmarkResult merge_push_results(const PushBenchmarkConfig& c, const PushBenchmarkResult& parts);
std::string summary_markdown(const PushBenchmarkConfig& c, const PushBenchmarkResult& r);
// Thresholds per phase, one line per mode, one panel per direction (PNG through gnuplot). Empty on success.
std::string plot_thresholds(const PushBenchmarkConfig& c, const PushBenchmarkResult& r, const std::filesystem::path& png);

}  // namespace darwin::experiment
