// darwin-experiment: experiments on darwin-walk driving darwin-sim's ODE robot over a pty in lockstep,
// judged from the simulator's ground truth. Subcommand `push`: the push-recovery benchmark.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <thread>
#include <fstream>
#include <sstream>

#include "darwin/experiment/paper_experiment.hpp"
#include "darwin/experiment/push_benchmark.hpp"
#include "darwin/experiment/run_cache.hpp"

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


int fail(int code, const std::string& message) {
  std::fprintf(stderr, "darwin-experiment: %s\n", message.c_str());
  return code;
}

// Everything `push` takes; kept apart from the config so that a split sweep can write it out as
// arguments and `collect` can read it back through the same definitions.
struct PushOptions {
  PushBenchmarkConfig c;
  std::string modes = "preview,gyro,fuzzy,lqr", directions = "+y,-y,+x,-x", phases;
  std::string out_dir = "experiment-out/push", cache_dir, emit_jobs;
  bool no_cache = false, smoke = false, compare_only = false;
  std::filesystem::path out;
};

void add_push_options(CLI::App* push, PushOptions& o) {
  PushBenchmarkConfig& c = o.c;
  c.base_scenario = std::filesystem::path(DARWIN_ASSETS_DIR) / "scenarios" / "push-sideways.yaml";
  c.jobs = std::max(1u, std::thread::hardware_concurrency());
  push->add_option("--modes", o.modes, "balance modes, comma-separated (darwin-walk --balance)");
  push->add_option("--directions", o.directions, "push directions in the start heading's frame: +y,-y,+x,-x");
  push->add_option("--phases", o.phases, "gait phases (default all): standing, double_support, ss_{left,right}_{early,mid,late}, paper");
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
  push->add_option("--reference-seconds", c.reference_walk_s, "the undisturbed walk the phases are read from (s; default 8)")
      ->check(CLI::Range(4.0, 120.0));
  push->add_option("--jobs,-j", c.jobs, "darwin-sim / darwin-walk pairs at once (default: the number of cores)")->check(CLI::Range(1, 64));
  push->add_option("--out", o.out_dir, "output folder: push_thresholds.csv/.png, push_summary.md, cache/ (default experiment-out/push)");
  push->add_option("--cache", o.cache_dir, "run cache folder (default OUT/cache)");
  push->add_flag("--no-cache", o.no_cache, "rerun every run (results are still not written to the cache)");
  push->add_flag("--keep-runs", c.keep_runs, "keep every run's logs under OUT/runs/");
  push->add_flag("--smoke", o.smoke, "a quick check of the chain: gyro, +y, the paper's time, 30 % bracket, no comparison");
  push->add_flag("--compare-only", o.compare_only, "measure no thresholds: only the reference walks and the comparisons");
  push->add_option("--emit-jobs", o.emit_jobs,
                   "write the sweep as one command line per cell into FILE (for GNU parallel or a Slurm array) instead of "
                   "running it; then: darwin-experiment collect OUT");
}

std::string finish(PushOptions& o) {
  PushBenchmarkConfig& c = o.c;
  c.modes = split_list(o.modes);
  c.directions = split_list(o.directions);
  if (!o.phases.empty()) c.phases = split_list(o.phases);
  if (o.smoke) {
    c.modes = {"gyro"}, c.directions = {"+y"}, c.phases = {"paper"};
    c.bisection.tolerance = 0.3, c.compare_impulse_Ns = 0, c.reference_walk_s = 7.0;
  }
  c.measure_cells = !o.compare_only;
  o.out = o.out_dir;
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return "cannot create " + o.out.string() + ": " + ec.message();
  if (::access(o.out.c_str(), W_OK) != 0) return o.out.string() + ": the output folder cannot be written";
  c.work_dir = o.out / "runs";
  if (!o.no_cache) c.cache_dir = o.cache_dir.empty() ? o.out / "cache" : std::filesystem::path(o.cache_dir);
  return check(c);
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ",") + s;
  return out;
}

std::string fmt(double v) {  // the shortest text that reads back as exactly v
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Every setting that decides a result, as push arguments (all explicit, so that a job on another
// machine cannot pick up a different default); the grid, output, cache and jobs are left to the caller.
std::vector<std::string> setting_args(const PushOptions& o) {
  const auto& c = o.c;
  std::vector<std::string> a{"--walk", c.walk_command, "--scenario", std::filesystem::absolute(c.base_scenario).string(),
                             "--push-duration", fmt(c.push_duration_s), "--survive", fmt(c.survive_s), "--tolerance",
                             fmt(c.bisection.tolerance), "--start", fmt(c.bisection.start), "--max-impulse",
                             fmt(c.bisection.maximum), "--reference-seconds", fmt(c.reference_walk_s), "--sim",
                             std::filesystem::absolute(c.sim_exe).string(), "--walk-exe",
                             std::filesystem::absolute(c.walk_exe).string()};
  if (!c.controller_config.empty()) a.insert(a.end(), {"--config", std::filesystem::absolute(c.controller_config).string()});
  for (const auto& s : c.sim_args) a.push_back("--sim-arg=" + s);
  for (const auto& w : c.walk_args) a.push_back("--walk-arg=" + w);
  if (o.no_cache) a.push_back("--no-cache");
  return a;
}

std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

// One line per cell (and one per mode for the comparisons); OUT/sweep.args records the whole sweep
// for `collect`.
int emit_jobs(const PushOptions& o) {
  const auto& c = o.c;
  const auto jobs_dir = std::filesystem::absolute(o.out) / "jobs";
  const auto cache = std::filesystem::absolute(c.cache_dir.empty() ? o.out / "cache" : c.cache_dir);
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  auto line_of = [&](const std::vector<std::string>& grid, const std::string& name) {
    std::vector<std::string> args{self, "push"};
    const auto settings = setting_args(o);
    args.insert(args.end(), settings.begin(), settings.end());
    args.insert(args.end(), grid.begin(), grid.end());
    args.insert(args.end(), {"--jobs", "1", "--out", (jobs_dir / name).string()});
    if (!o.no_cache) args.insert(args.end(), {"--cache", cache.string()});
    std::string line;
    for (const auto& a : args) line += (line.empty() ? "" : " ") + shell_quoted(a);
    return line + " > /dev/null\n";
  };
  std::string text;
  int lines = 0;
  if (c.measure_cells)
    for (const auto& m : c.modes)
      for (const auto& d : c.directions)
        for (const auto& p : c.phases) {
          text += line_of({"--modes", m, "--directions", d, "--phases", p, "--compare-impulse", "0"}, m + "_" + d + "_" + p);
          ++lines;
        }
  if (c.compare_impulse_Ns > 0)
    for (const auto& m : c.modes) {
      text += line_of({"--modes", m, "--phases", "paper", "--compare-only", "--compare-impulse", fmt(c.compare_impulse_Ns)},
                      m + "_compare");
      ++lines;
    }
  std::vector<std::string> sweep = setting_args(o);
  sweep.insert(sweep.end(), {"--modes", join(c.modes), "--directions", join(c.directions), "--phases", join(c.phases),
                             "--compare-impulse", fmt(c.compare_impulse_Ns)});
  if (!c.measure_cells) sweep.push_back("--compare-only");
  std::string args_text;
  for (const auto& a : sweep) args_text += a + "\n";
  if (!write_file_whole(o.emit_jobs, text) || !write_file_whole(o.out / "sweep.args", args_text))
    return fail(1, "cannot write " + o.emit_jobs + " or " + (o.out / "sweep.args").string());
  std::fprintf(stderr, "darwin-experiment: %d jobs in %s; run them (e.g. parallel --jobs 2 < %s), then: darwin-experiment collect %s\n",
               lines, o.emit_jobs.c_str(), o.emit_jobs.c_str(), o.out.c_str());
  return 0;
}

int report_errors(const PushBenchmarkResult& r) {
  int errors = 0;
  for (const auto& cell : r.cells) errors += !cell.threshold.error.empty();
  if (errors) std::fprintf(stderr, "darwin-experiment: %d cells could not be measured (see push_thresholds.csv)\n", errors);
  return errors ? 1 : 0;
}

int run_collect(const std::filesystem::path& dir) {
  std::ifstream in(dir / "sweep.args");
  if (!in) return fail(2, (dir / "sweep.args").string() + ": not the folder of a push --emit-jobs sweep");
  std::vector<std::string> args{"push"};
  for (std::string line; std::getline(in, line);) args.push_back(line);
  CLI::App app;
  auto* push = app.add_subcommand("push");
  PushOptions o;
  add_push_options(push, o);
  std::string sim, walk;
  push->add_option("--sim", sim);
  push->add_option("--walk-exe", walk);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last-first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return fail(2, (dir / "sweep.args").string() + ": " + e.what());
  }
  o.c.sim_exe = sim, o.c.walk_exe = walk, o.out_dir = dir.string();
  o.no_cache = true;  // collect runs nothing
  if (auto err = finish(o); !err.empty()) return fail(2, err);
  PushBenchmarkResult parts;
  int jobs = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "jobs", ec)) {
    std::string error;
    if (!read_push_results(entry.path(), parts, error)) std::fprintf(stderr, "darwin-experiment: skipped %s\n", error.c_str());
    else ++jobs;
  }
  const auto merged = merge_push_results(o.c, parts);
  std::printf("%s", summary_markdown(o.c, merged).c_str());
  std::string warning;
  if (auto err = write_push_results(o.c, merged, dir, warning); !err.empty()) return fail(1, err);
  if (!warning.empty()) std::fprintf(stderr, "darwin-experiment: no plot: %s\n", warning.c_str());
  std::fprintf(stderr, "darwin-experiment: collected %d jobs\n", jobs);
  return report_errors(merged);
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
  PushOptions po;
  add_push_options(push, po);
  auto* collect = cli.add_subcommand("collect", "merge the results of a sweep split with push --emit-jobs into one table");
  std::string collect_dir;
  collect->add_option("DIR", collect_dir, "the --out folder of the push --emit-jobs run")->required()->check(CLI::ExistingDirectory);
  std::string sim_exe, walk_exe;
  for (auto* sub : {paper, push}) {
    sub->add_option("--sim", sim_exe, "darwin-sim executable (default: beside this program, the build tree, PATH)");
    sub->add_option("--walk-exe", walk_exe, "darwin-walk executable (default: as --sim)");
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "darwin-experiment: %s (see --help)\n", e.what());
    return 2;
  }
  const std::string sim = sim_exe.empty() ? find_program("darwin-sim", "sim/app") : sim_exe;
  const std::string walker = walk_exe.empty() ? find_program("darwin-walk", "controller/app") : walk_exe;
  if (paper->parsed()) {
    pc.sim_exe = sim, pc.walk_exe = walker, pc.out_dir = paper_out;
    if (auto err = check(pc); !err.empty()) return fail(2, err);
    const auto r = run_paper_experiment(pc, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    if (!r.error.empty()) return fail(1, r.error);
    int failed = 0;
    for (const auto& f : r.figures) {
      std::string title = f.title;  // one line per figure: the title's line breaks become "; "
      for (std::size_t at; (at = title.find('\n')) != std::string::npos;) title.replace(at, 1, "; ");
      if (f.error.empty()) std::printf("%s  %s\n", f.png.c_str(), title.c_str());
      else std::printf("%s  FAILED: %s\n", f.name.c_str(), f.error.c_str()), ++failed;
    }
    return failed ? 1 : 0;
  }
  if (collect->parsed()) return run_collect(collect_dir);
  po.c.sim_exe = sim, po.c.walk_exe = walker;
  if (auto err = finish(po); !err.empty()) return fail(2, err);
  if (!po.emit_jobs.empty()) return emit_jobs(po);
  const auto result = run_push_benchmark(po.c, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
  if (!result.error.empty()) return fail(1, result.error);
  std::printf("%s", summary_markdown(po.c, result).c_str());
  std::string warning;
  if (auto err = write_push_results(po.c, result, po.out, warning); !err.empty()) return fail(1, err);
  if (!warning.empty()) std::fprintf(stderr, "darwin-experiment: no plot: %s\n", warning.c_str());
  return report_errors(result);
}
