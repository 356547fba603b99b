#pragma once
// One closed-loop run: darwin-sim (ODE plant, lockstep, on a fresh pty) and darwin-walk driving it,
// each writing its CSV log into the run's directory, judged afterwards from those logs.
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "darwin/experiment/run_table.hpp"

namespace darwin::experiment {

struct PairRunSpec {
  std::string sim_exe, walk_exe;
  std::filesystem::path dir;            // created if missing; holds the pty link, logs, outputs
  std::string scenario_yaml;            // written to dir/scenario.yaml and passed with --scenario (if set)
  std::vector<std::string> sim_args;    // besides --pty, --plant ode, --clock lockstep, --log, --scenario
  std::vector<std::string> walk_args;   // besides --port, --clock lockstep, --log
  std::chrono::milliseconds timeout{std::chrono::minutes(5)};
};

struct PairRunResult {
  bool completed = false;  // both programs ran to their end within the timeout
  std::string error;       // why not, in one line
  int sim_exit = -1, walk_exit = -1;
  std::string walk_stdout, walk_stderr, sim_stderr;
  Table truth, controller;  // dir/truth.csv and dir/controller.csv
};

// Never throws for a failed run: `completed` and `error` say what happened.
PairRunResult run_pair(const PairRunSpec& spec);

}  // namespace darwin::experiment
