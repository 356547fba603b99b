#include "darwin/experiment/pair_run.hpp"

#include <signal.h>

#include <fstream>
#include <memory>
#include <thread>

#include "darwin/experiment/child_process.hpp"
#include "text.hpp"

namespace darwin::experiment {

using text::first_line;

PairRunResult run_pair(const PairRunSpec& spec) {
  PairRunResult r;
  std::error_code ec;
  std::filesystem::create_directories(spec.dir, ec);
  if (ec) {
    r.error = "cannot create " + spec.dir.string() + ": " + ec.message();
    return r;
  }
  const auto pty = spec.dir / "pty", truth = spec.dir / "truth.csv", controller = spec.dir / "controller.csv";
  std::filesystem::remove(pty, ec);
  std::vector<std::string> sim_args{"--pty", pty.string(), "--plant", "ode", "--clock", "lockstep", "--log", truth.string()};
  if (!spec.scenario_yaml.empty()) {
    const auto path = spec.dir / "scenario.yaml";
    std::ofstream(path) << spec.scenario_yaml;
    sim_args.insert(sim_args.end(), {"--scenario", path.string()});
  }
  sim_args.insert(sim_args.end(), spec.sim_args.begin(), spec.sim_args.end());
  const auto deadline = std::chrono::steady_clock::now() + spec.timeout;
  auto left = [&] {
    return std::max(std::chrono::milliseconds(1),
                    std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
  };
  ChildProcess sim(spec.sim_exe, sim_args, spec.dir, "darwin-sim");
  if (!sim.ok()) {
    r.error = sim.error();
    return r;
  }
  while (!std::filesystem::is_symlink(pty, ec)) {
    if (!sim.running() || std::chrono::steady_clock::now() > deadline) {
      r.sim_exit = sim.wait(std::chrono::milliseconds(100));
      r.sim_stderr = sim.stderr_text();
      r.error = "darwin-sim did not open its pty: " + first_line(r.sim_stderr);
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::vector<std::string> walk_args{"--port", pty.string(), "--clock", "lockstep", "--log", controller.string()};
  walk_args.insert(walk_args.end(), spec.walk_args.begin(), spec.walk_args.end());
  {
    ChildProcess walk(spec.walk_exe, walk_args, spec.dir, "darwin-walk");
    if (!walk.ok()) {
      r.error = walk.error();
      return r;
    }
    r.walk_exit = walk.wait(left());
    r.walk_stdout = walk.stdout_text();
    r.walk_stderr = walk.stderr_text();
    if (r.walk_exit == -1) r.error = "darwin-walk did not finish within the run's timeout";
  }
  // darwin-sim serves until told to stop; SIGTERM makes it flush and close its log.
  sim.signal(SIGTERM);
  r.sim_exit = sim.wait(std::chrono::seconds(10));
  r.sim_stderr = sim.stderr_text();
  if (r.sim_exit == -1 && r.error.empty()) r.error = "darwin-sim did not stop on SIGTERM";
  r.truth = read_csv(truth);
  r.controller = read_csv(controller);
  // A controller that refused to start (bad option or config) is the cause, not the empty logs.
  if (r.error.empty() && r.controller.rows == 0 && r.walk_exit != 0)
    r.error = "darwin-walk exited " + std::to_string(r.walk_exit) + ": " + first_line(r.walk_stderr);
  if (r.error.empty() && r.truth.rows == 0) r.error = "darwin-sim wrote no ground truth: " + first_line(r.sim_stderr);
  if (r.error.empty() && r.controller.rows == 0) r.error = "darwin-walk wrote no log: " + first_line(r.walk_stderr);
  r.completed = r.error.empty();
  return r;
}

}  // namespace darwin::experiment
