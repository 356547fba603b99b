#pragma once
// The paper's experiment in one call: every figure behind "Supervisory Fuzzy walking for a Humanoid
// Robot" (Figs 5, 6, 8-12) regenerated from this project's own controller and simulator, each as a
// PNG and the CSV behind it. Closed-loop figures come from darwin-walk driving darwin-sim's ODE
// robot over a pty in lockstep, measured from the ground truth (true CoP, true COM).
#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace darwin::experiment {

struct PaperExperimentConfig {
  std::string sim_exe, walk_exe;
  std::filesystem::path base_scenario;      // start pose and conditions; pushes replaced
  std::filesystem::path controller_config;  // darwin-walk --config, optional
  std::filesystem::path out_dir;
  std::string walk_command = "0.1,0,0";
  double walk_s = 10.0;
  // The paper's coronal push (Figs 11, 12): it gives no magnitude; this project's reading is 8 N for
  // 0.1 s at the trunk point below, 1.5 s after the first step (assets/scenarios/push-sideways.yaml).
  double push_impulse_Ns = 0.8, push_duration_s = 0.1, push_after_first_step_s = 1.5;
  std::string push_direction = "+y";
  std::array<double, 3> push_point_m{-0.05, 0.0, -0.08};
  std::string baseline_mode = "preview", fuzzy_mode = "fuzzy";  // the two controllers compared
  std::vector<std::string> sim_args, walk_args;
  int jobs = 2;
};

std::string check(const PaperExperimentConfig& c);  // empty if it can run

struct PaperFigure {
  std::string name;  // "fig5_preview_gains", ...
  std::filesystem::path png, csv;
  std::string title;
  std::string error;  // empty if both files were written
};

struct PaperExperimentResult {
  std::vector<PaperFigure> figures;
  std::string error;  // the experiment could not run at all
};

PaperExperimentResult run_paper_experiment(const PaperExperimentConfig& c,
                                           const std::function<void(const std::string&)>& progress = {});

}  // namespace darwin::experiment
