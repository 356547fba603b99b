// darwin-experiment: experiments on darwin-walk driving darwin-sim's ODE robot over a pty in lockstep,
// judged from the simulator's ground truth. Subcommand `push`: the push-recovery benchmark.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "darwin/experiment/paper_experiment.hpp"
#include "darwin/experiment/push_benchmark.hpp"

namespace {

using namespace darwin::experiment;

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// darwin-sim / darwin-walk: beside this program (an install), in the build tree, or on PATH.
std::string find_program(const std::string& name, const std::string& build_subdir) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
  for (const auto& candidate : {self / name, self.parent_path().parent_path() / build_subdir / name})
    if (!ec && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    for (std::string dir; std::getline(ss, dir, ':');)
      if (::access((std::filesystem::path(dir) / name).c_str(), X_OK) == 0) return (std::filesystem::path(dir) / name).string();
  }
  return {};
}

bool write_file(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out.flush()) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"darwin-experiment: experiments on darwin-walk driving darwin-sim's ODE DARwIn-OP (lockstep, over a pty)"};
  cli.require_subcommand(1);
  auto* paper = cli.add_subcommand("paper", "the paper's figures (5, 6, 8-12) as PNG + CSV from this project's controller and simulator");
  PaperExperimentConfig pc;
  std::string paper_out = "experiment-out/paper";
  pc.base_scenario = std::filesystem::path(DARWIN_ASSETS_DIR) / "scenarios" / "push-sideways.yaml";
  paper->add_option("--out", paper_out, "output folder (default experiment-out/paper)");
  paper->add_option("--walk", pc.walk_command, "walk command VX,VY,WZ (default 0.1,0,0)");
  paper->add_option("--seconds", pc.walk_s, "walk duration (s; default 10)")->check(CLI::Range(4.0, 600.0));
  paper->add_option("--push-impulse", pc.push_impulse_Ns, "the sideways push of Figs 11-12 (N*s; default 0.8)")->check(CLI::Range(0.001, 100.0));
  paper->add_option("--push-direction", pc.push_direction, "+y (default), -y, +x or -x")->check(CLI::IsMember({"+y", "-y", "+x", "-x"}));
  paper->add_option("--baseline", pc.baseline_mode, "the controller of Figs 6, 9, 11 (default preview)")
      ->check(CLI::IsMember({"preview", "gyro", "fuzzy", "lqr"}));
  paper->add_option("--compare", pc.fuzzy_mode, "the controller of Figs 10, 12 (default fuzzy)")
      ->check(CLI::IsMember({"preview", "gyro", "fuzzy", "lqr"}));
  paper->add_option("--scenario", pc.base_scenario, "base scenario (start pose, conditions); its pushes are replaced")->check(CLI::ExistingFile);
  paper->add_option("--config", pc.controller_config, "darwin-walk --config")->check(CLI::ExistingFile);
  paper->add_option("--sim-arg", pc.sim_args, "extra darwin-sim argument (repeatable)");
  paper->add_option("--walk-arg", pc.walk_args, "extra darwin-walk argument (repeatable)");

  auto* push = cli.add_subcommand("push", "push-recovery benchmark: the largest impulse survived per mode, direction and gait phase");
  PushBenchmarkConfig c;
  std::string modes = "preview,gyro,fuzzy,lqr", directions = "+y,-y,+x,-x", phases, out_dir = "experiment-out/push";
  std::string sim_exe, walk_exe;
  bool no_cache = false, smoke = false;
  c.base_scenario = std::filesystem::path(DARWIN_ASSETS_DIR) / "scenarios" / "push-sideways.yaml";
  push->add_option("--modes", modes, "balance modes, comma-separated (darwin-walk --balance)");
  push->add_option("--directions", directions, "push directions in the start heading's frame: +y,-y,+x,-x");
  push->add_option("--phases", phases, "gait phases (default all): standing, double_support, ss_{left,right}_{early,mid,late}, paper");
  push->add_option("--walk", c.walk_command, "walk command VX,VY,WZ (m/s, m/s, rad/s); default 0.1,0,0");
  push->add_option("--scenario", c.base_scenario, "base scenario: start pose and conditions (extra_trunk_mass, ground slope); its pushes are replaced")
      ->check(CLI::ExistingFile);
  push->add_option("--config", c.controller_config, "darwin-walk --config")->check(CLI::ExistingFile);
  push->add_option("--sim-arg", c.sim_args, "extra darwin-sim argument (repeatable), e.g. --sim-arg=--seed --sim-arg=2");
  push->add_option("--walk-arg", c.walk_args, "extra darwin-walk argument (repeatable)");
  push->add_option("--push-duration", c.push_duration_s, "push duration (s; default 0.1)")->check(CLI::Range(0.001, 2.0));
  push->add_option("--survive", c.survive_s, "seconds without a fall after the push that count as survived (default 4)")
      ->check(CLI::Range(0.1, 60.0));
  push->add_option("--tolerance", c.bisection.tolerance, "bisection stops at this relative bracket (default 0.05)")
      ->check(CLI::Range(0.001, 0.9));
  push->add_option("--start", c.bisection.start, "first impulse tried (N*s; default 1)")->check(CLI::Range(0.01, 100.0));
  push->add_option("--max-impulse", c.bisection.maximum, "largest impulse tried (N*s; default 8)")->check(CLI::Range(0.01, 100.0));
  push->add_option("--compare-impulse", c.compare_impulse_Ns,
                   "every mode at this impulse at the paper's time, +y and -y: tracking and COM jerk (N*s; default 0.8; 0 = off)")
      ->check(CLI::Range(0.0, 100.0));
  push->add_option("--jobs,-j", c.jobs, "darwin-sim / darwin-walk pairs at once (default 1)")->check(CLI::Range(1, 64));
  push->add_option("--out", out_dir, "output folder: push_thresholds.csv, push_summary.md, cache/ (default experiment-out/push)");
  push->add_flag("--no-cache", no_cache, "rerun every run (results are still not written to the cache)");
  push->add_flag("--keep-runs", c.keep_runs, "keep every run's logs under OUT/runs/");
  for (auto* sub : {paper, push}) {
    sub->add_option("--sim", sim_exe, "darwin-sim executable (default: beside this program, the build tree, PATH)");
    sub->add_option("--walk-exe", walk_exe, "darwin-walk executable (default: as --sim)");
  }
  push->add_flag("--smoke", smoke, "a quick check of the chain: gyro, +y, the paper's time, 30 % bracket, no comparison");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "darwin-experiment: %s (see --help)\n", e.what());
    return 2;
  }
  c.sim_exe = sim_exe.empty() ? find_program("darwin-sim", "sim/app") : sim_exe;
  c.walk_exe = walk_exe.empty() ? find_program("darwin-walk", "controller/app") : walk_exe;
  if (paper->parsed()) {
    pc.sim_exe = c.sim_exe, pc.walk_exe = c.walk_exe, pc.out_dir = paper_out;
    if (auto err = check(pc); !err.empty()) {
      std::fprintf(stderr, "darwin-experiment: %s\n", err.c_str());
      return 2;
    }
    const auto r = run_paper_experiment(pc, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    if (!r.error.empty()) {
      std::fprintf(stderr, "darwin-experiment: %s\n", r.error.c_str());
      return 1;
    }
    int failed = 0;
    for (const auto& f : r.figures) {
      if (f.error.empty()) std::printf("%s  %s\n", f.png.c_str(), f.title.c_str());
      else std::printf("%s  FAILED: %s\n", f.name.c_str(), f.error.c_str()), ++failed;
    }
    return failed ? 1 : 0;
  }
  c.modes = split_list(modes);
  c.directions = split_list(directions);
  if (!phases.empty()) c.phases = split_list(phases);
  if (smoke) {
    c.modes = {"gyro"}, c.directions = {"+y"}, c.phases = {"paper"};
    c.bisection.tolerance = 0.3, c.compare_impulse_Ns = 0, c.reference_walk_s = 7.0;
  }
  const std::filesystem::path out = out_dir;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "darwin-experiment: cannot create %s: %s\n", out.c_str(), ec.message().c_str());
    return 2;
  }
  c.work_dir = out / "runs";
  if (!no_cache) c.cache_dir = out / "cache";
  if (auto err = check(c); !err.empty()) {
    std::fprintf(stderr, "darwin-experiment: %s\n", err.c_str());
    return 2;
  }
  const auto result = run_push_benchmark(c, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
  if (!result.error.empty()) {
    std::fprintf(stderr, "darwin-experiment: %s\n", result.error.c_str());
    return 1;
  }
  const std::string summary = summary_markdown(c, result);
  std::printf("%s", summary.c_str());
  if (!write_file(out / "push_thresholds.csv", cells_csv(result)) || !write_file(out / "push_summary.md", summary)) {
    std::fprintf(stderr, "darwin-experiment: cannot write the results into %s\n", out.c_str());
    return 1;
  }
  if (auto err = plot_thresholds(c, result, out / "push_thresholds.png"); !err.empty())
    std::fprintf(stderr, "darwin-experiment: no plot: %s\n", err.c_str());
  int errors = 0;
  for (const auto& cell : result.cells) errors += !cell.threshold.error.empty();
  if (errors) std::fprintf(stderr, "darwin-experiment: %d cells could not be measured (see push_thresholds.csv)\n", errors);
  return errors ? 1 : 0;
}
