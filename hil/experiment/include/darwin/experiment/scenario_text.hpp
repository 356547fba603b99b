#pragma once
// darwin-sim scenarios written for a run: a base scenario (start pose, conditions such as extra trunk
// mass or a slope) with its pushes replaced by the run's own.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace darwin::experiment {

struct ScenarioPush {
  double time_s = 0, duration_s = 0.1;
  std::array<double, 3> force_n{0, 0, 0};   // world frame
  std::array<double, 3> point_m{0, 0, 0};   // trunk frame
};

// The base scenario's YAML without its pushes; empty with `error` set if unreadable.
std::string load_base_scenario(const std::filesystem::path& path, std::string& error);

// `base` (from load_base_scenario) with exactly these pushes (and no end_time).
std::string scenario_with_pushes(const std::string& base, const std::vector<ScenarioPush>& pushes);

// Unit vector of "+y", "-y", "+x", "-x" (world axes); zero for anything else.
std::array<double, 3> push_direction(const std::string& name);

}  // namespace darwin::experiment
