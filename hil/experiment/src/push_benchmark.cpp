#include "darwin/experiment/push_benchmark.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "darwin/experiment/pair_run.hpp"
#include "darwin/experiment/plot.hpp"
#include "darwin/experiment/run_cache.hpp"
#include "darwin/experiment/scenario_text.hpp"
#include "text.hpp"

namespace darwin::experiment {

namespace {

using text::first_line;
using text::fmt;

double number(const RunValues& v, const std::string& k) {
  const auto it = v.find(k);
  return it == v.end() ? NAN : std::strtod(it->second.c_str(), nullptr);
}

// What every run of one sweep shares: the executables, scenario and config versions, the timing.
struct Sweep {
  const PushBenchmarkConfig& c;
  RunCache cache;
  std::string base_yaml;  // the base scenario, without its pushes
  std::string fixed_key;  // the part of every cache key that does not vary between runs
  double walk_start = 0;  // controller t_run of the first walking period (start-up done)
  double period = 0.01;
  std::atomic<int> executed{0}, cached{0}, run_counter{0};

  Sweep(const PushBenchmarkConfig& config) : c(config), cache(config.cache_dir) {}

  std::string scenario_with(const std::vector<ScenarioPush>& pushes) const { return scenario_with_pushes(base_yaml, pushes); }

  PairRunResult run(const std::string& tag, const std::string& scenario, const std::vector<std::string>& walk_args) {
    PairRunSpec spec;
    spec.sim_exe = c.sim_exe;
    spec.walk_exe = c.walk_exe;
    spec.dir = c.work_dir / (tag + "-" + std::to_string(run_counter++));
    spec.scenario_yaml = scenario;
    spec.sim_args = {"--stop-on-fall"};
    spec.sim_args.insert(spec.sim_args.end(), c.sim_args.begin(), c.sim_args.end());
    if (!c.controller_config.empty()) spec.walk_args = {"--config", c.controller_config.string()};
    // A reply deadline far above a loaded machine's scheduling delays (with `jobs` pairs running): in
    // lockstep a retried BULK_READ advances the simulation one more period, so a late reply would make
    // the run depend on the machine. (It costs the start-up probes of absent FSR feet 4 deadlines.)
    spec.walk_args.insert(spec.walk_args.end(), {"--timeout-margin-ms", "200"});
    spec.walk_args.insert(spec.walk_args.end(), walk_args.begin(), walk_args.end());
    spec.walk_args.insert(spec.walk_args.end(), c.walk_args.begin(), c.walk_args.end());
    auto r = run_pair(spec);
    ++executed;
    if (!c.keep_runs) {
      std::error_code ec;
      std::filesystem::remove_all(spec.dir, ec);
    }
    return r;
  }

  // One pushed run (impulse 0 = none) with its verdict and metrics, from the cache when it is there.
  PushRun push_run(const std::string& mode, const PushPhase& phase, const std::string& direction, double impulse) {
    const double push_sim_time = phase.controller_time + period;  // the truth row after that period's read
    const double end_controller = phase.controller_time + c.push_duration_s + c.survive_s;
    std::ostringstream key;
    key << fixed_key << "|mode=" << mode << "|stand=" << phase.standing << "|t=" << fmt(phase.controller_time, "%.4f")
        << "|dir=" << direction << "|impulse=" << fmt(impulse, "%.9g");
    const std::string k = key.str();
    PushRun out;
    if (auto hit = cache.get(k)) {
      ++cached;
      out.ran = true, out.cached = true;
      out.survived = (*hit)["survived"] == "1";
      out.tracking_rms_m = number(*hit, "tracking_rms_m");
      out.peak_com_jerk = number(*hit, "peak_com_jerk");
      return out;
    }
    std::vector<ScenarioPush> pushes;
    if (impulse > 0) {
      ScenarioPush p{push_sim_time, c.push_duration_s, push_direction(direction), c.push_point_m};
      for (double& f : p.force_n) f *= impulse / c.push_duration_s;
      pushes.push_back(p);
    }
    const std::string seconds = fmt(end_controller - walk_start, "%.3f");
    std::vector<std::string> walk_args{"--balance", mode};
    if (phase.standing) walk_args.insert(walk_args.end(), {"--duration", seconds});
    else walk_args.insert(walk_args.end(), {"--walk", c.walk_command + "@" + seconds});
    const auto r = run(mode + "-" + phase.name, scenario_with(pushes), walk_args);
    if (!r.completed) {
      out.error = r.error;
      return out;
    }
    // darwin-walk giving up the walk itself (exit 4: the pattern generator could not follow, e.g. an
    // IK target out of reach after the push) is not survival either.
    const bool fallen = fell(r.truth) || r.walk_exit == 5 || r.walk_exit == 4;
    if (!fallen && r.walk_exit != 0) {
      out.error = "darwin-walk exited " + std::to_string(r.walk_exit) + ": " + first_line(r.walk_stderr);
      return out;
    }
    const auto& t = r.truth.col("t");
    if (!fallen && (t.empty() || t.back() < end_controller)) {
      out.error = "the run ended at " + fmt(t.empty() ? 0.0 : t.back()) + " s, before the survival window closed";
      return out;
    }
    out.ran = true;
    out.survived = !fallen;
    if (!phase.standing)
      out.tracking_rms_m = foot_relative_tracking(r.truth, r.controller, period, phase.controller_time,
                                                  phase.controller_time + c.metrics_window_s)
                               .rms_m;
    out.peak_com_jerk = peak_com_jerk(r.truth, push_sim_time, push_sim_time + c.metrics_window_s);
    std::string err;
    cache.put(k, {{"survived", out.survived ? "1" : "0"}, {"tracking_rms_m", fmt(out.tracking_rms_m, "%.9g")},
                  {"peak_com_jerk", fmt(out.peak_com_jerk, "%.9g")}},
              err);  // a cache that cannot be written only costs a rerun
    return out;
  }
};

template <class F>
void parallel_for(int jobs, std::size_t n, F&& body) {
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < std::max(1, jobs); ++w)
    workers.emplace_back([&] {
      for (std::size_t i; (i = next++) < n;) body(i);
    });
  for (auto& w : workers) w.join();
}

}  // namespace

std::string check(const PushBenchmarkConfig& c) {
  if (c.sim_exe.empty() || c.walk_exe.empty()) return "need the darwin-sim and darwin-walk executables";
  for (const auto* exe : {&c.sim_exe, &c.walk_exe})
    if (!std::filesystem::exists(*exe)) return *exe + ": no such program";
  if (c.modes.empty() || c.directions.empty() || c.phases.empty()) return "need at least one mode, direction and phase";
  for (const auto& d : c.directions)
    if (d != "+y" && d != "-y" && d != "+x" && d != "-x") return "direction '" + d + "': expected +y, -y, +x or -x";
  const auto names = push_phase_names();
  for (const auto& p : c.phases)
    if (std::find(names.begin(), names.end(), p) == names.end()) return "phase '" + p + "': not one of the benchmark's phases";
  if (!(c.push_duration_s > 0) || !(c.survive_s > 0) || !(c.metrics_window_s > 0)) return "durations must be positive";
  if (!(c.compare_impulse_Ns >= 0)) return "compare impulse must be >= 0";
  if (c.jobs < 1 || c.jobs > 64) return "jobs must be in 1..64";
  if (c.base_scenario.empty() || !std::filesystem::exists(c.base_scenario))
    return "base scenario " + c.base_scenario.string() + ": no such file";
  if (!c.controller_config.empty() && !std::filesystem::exists(c.controller_config))
    return "controller config " + c.controller_config.string() + ": no such file";
  if (c.work_dir.empty()) return "need a work directory";
  return check(c.bisection);
}

PushBenchmarkResult run_push_benchmark(const PushBenchmarkConfig& c, const std::function<void(const std::string&)>& progress) {
  PushBenchmarkResult result;
  if (auto err = check(c); !err.empty()) {
    result.error = err;
    return result;
  }
  Sweep sweep(c);
  const auto began = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count(); };
  sweep.base_yaml = load_base_scenario(c.base_scenario, result.error);
  if (!result.error.empty()) return result;
  std::ostringstream fixed;
  // The version names how results and metrics are computed: change it whenever they change, so that
  // older cached results are not mixed in (v2: foot-relative tracking at the ankle-axis point).
  fixed << "push-v2|sim=" << file_fingerprint(c.sim_exe) << "|walk=" << file_fingerprint(c.walk_exe)
        << "|scenario=" << hash_hex(sweep.base_yaml)
        << "|config=" << (c.controller_config.empty() ? "default" : content_fingerprint(c.controller_config))
        << "|cmd=" << c.walk_command << "|dur=" << c.push_duration_s << "|point=" << c.push_point_m[0] << ','
        << c.push_point_m[1] << ',' << c.push_point_m[2] << "|survive=" << c.survive_s << "|window=" << c.metrics_window_s;
  for (const auto& a : c.sim_args) fixed << "|sim:" << a;
  for (const auto& a : c.walk_args) fixed << "|walk:" << a;
  sweep.fixed_key = fixed.str();
  auto say = [&](const std::string& s) {
    static std::mutex m;
    std::lock_guard lock(m);
    if (progress) progress(s);
  };

  // Undisturbed walks, one per mode: the phases (from the first) and each mode's tracking.
  result.references.resize(c.modes.size());
  std::vector<std::vector<PushPhase>> phases_of(c.modes.size());
  parallel_for(c.jobs, c.modes.size(), [&](std::size_t i) {
    auto& ref = result.references[i];
    ref.mode = c.modes[i];
    const auto r = sweep.run("reference-" + ref.mode, sweep.scenario_with({}),
                             {"--balance", ref.mode, "--walk", c.walk_command + "@" + fmt(c.reference_walk_s)});
    if (r.completed && (fell(r.truth) || r.walk_exit == 5)) {
      ref.fell = true;
      ref.error = "the undisturbed walk fell (" + ref.mode + ")";
      return;
    }
    if (!r.completed || (r.walk_exit != 0 && r.walk_exit != 5)) {
      ref.error = r.completed ? "darwin-walk exited " + std::to_string(r.walk_exit) + ": " + first_line(r.walk_stderr) : r.error;
      return;
    }
    const auto track = foot_relative_tracking(r.truth, r.controller);
    ref.tracking_rms_m = track.rms_m, ref.single_support_rms_m = track.single_support_rms_m;
    ref.double_support_rms_m = track.double_support_rms_m;
    phases_of[i] = find_push_phases(r.controller, c.phase_options, ref.error);
    if (i == 0 && r.controller.rows > 1) {
      const auto& t = r.controller.col("t_run");
      sweep.walk_start = t[0], sweep.period = t[1] - t[0];
    }
    say("reference walk, " + ref.mode + ": foot-relative tracking " + fmt(1000 * ref.tracking_rms_m, "%.1f") + " mm" +
        (ref.error.empty() ? "" : "; " + ref.error));
  });
  if (!result.references[0].error.empty()) {
    result.error = "reference walk (" + c.modes[0] + "): " + result.references[0].error;
    return result;
  }
  // The plan's timing is the same in every mode; the first mode's phases serve all.
  std::map<std::string, PushPhase> phase_by_name;
  for (const auto& p : phases_of[0]) phase_by_name[p.name] = p;

  if (c.measure_cells)
    for (const auto& m : c.modes)
      for (const auto& d : c.directions)
        for (const auto& p : c.phases) {
          PushCell cell{m, d, p, phase_by_name[p].controller_time + sweep.period, {}, {}};
          result.cells.push_back(cell);
        }
  std::atomic<int> done{0}, failed{0};
  const double cells_began = elapsed();
  parallel_for(c.jobs, result.cells.size(), [&](std::size_t i) {
    auto& cell = result.cells[i];
    const PushPhase& phase = phase_by_name[cell.phase];
    std::string last_error;
    std::map<double, PushRun> runs;
    cell.threshold = bisect_threshold(
        [&](double impulse) -> std::optional<bool> {
          auto r = sweep.push_run(cell.mode, phase, cell.direction, impulse);
          runs[impulse] = r;
          if (!r.ran) {
            last_error = r.error;
            return std::nullopt;
          }
          return r.survived;
        },
        c.bisection, [&] { return last_error; });
    if (cell.threshold.survived > 0) cell.at_threshold = runs[cell.threshold.survived];
    failed += !cell.threshold.error.empty();
    const int n = ++done, total = static_cast<int>(result.cells.size());
    const double spent = elapsed() - cells_began, left = spent / n * (total - n);
    say("[" + std::to_string(n) + "/" + std::to_string(total) + ", " + std::to_string(failed.load()) + " failed, " +
        fmt(elapsed(), "%.0f") + " s, ~" + fmt(left, "%.0f") + " s left] " + cell.mode + " " + cell.direction + " " +
        cell.phase + ": " + fmt(cell.threshold.survived, "%.3f") + " N*s survived, " + fmt(cell.threshold.failed, "%.3f") +
        " fell (" + std::to_string(cell.threshold.trials) + " runs)" +
        (cell.threshold.error.empty() ? "" : "; ERROR " + cell.threshold.error));
  });

  // Every mode at one impulse at the paper's time: the recovery's cost (tracking, jerk) compared.
  if (c.compare_impulse_Ns > 0 && phase_by_name.count("paper")) {
    for (const auto& m : c.modes)
      for (const char* d : {"+y", "-y"}) result.comparisons.push_back({m, d, {}});
    parallel_for(c.jobs, result.comparisons.size(), [&](std::size_t i) {
      auto& cmp = result.comparisons[i];
      cmp.run = sweep.push_run(cmp.mode, phase_by_name["paper"], cmp.direction, c.compare_impulse_Ns);
    });
  }
  result.runs_executed = sweep.executed;
  result.runs_cached = sweep.cached;
  result.wall_s = elapsed();
  return result;
}

namespace {

// A free-text CSV field: quoted, inner quotes and line breaks replaced (one line per row).
std::string csv_text(std::string s) {
  for (char& ch : s)
    if (ch == '"') ch = '\'';
    else if (ch == '\n') ch = ' ';
  return "\"" + s + "\"";
}

// The fields of one CSV line (double-quoted fields may hold commas).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') quoted = !quoted;
    else if (ch == ',' && !quoted) out.emplace_back();
    else out.back() += ch;
  }
  return out;
}

// Rows of a CSV file as name -> text maps; false if missing or a row has the wrong width.
bool read_rows(const std::filesystem::path& path, std::vector<std::map<std::string, std::string>>& rows, std::string& error) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) {
    error = path.string() + ": missing or empty";
    return false;
  }
  const auto names = csv_fields(line);
  for (int n = 2; std::getline(in, line); ++n) {
    const auto f = csv_fields(line);
    if (f.size() != names.size()) {
      error = path.string() + ":" + std::to_string(n) + ": " + std::to_string(f.size()) + " fields, expected " +
              std::to_string(names.size());
      return false;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < f.size(); ++i) row[names[i]] = f[i];
    rows.push_back(std::move(row));
  }
  return true;
}

double to_number(const std::string& s) { return s == "nan" || s.empty() ? NAN : std::strtod(s.c_str(), nullptr); }

}  // namespace

std::string cells_csv(const PushBenchmarkResult& r) {
  std::string out =
      "mode,direction,phase,push_time_s,survived_Ns,failed_Ns,runs,below_minimum,above_maximum,tracking_rms_mm,"
      "peak_com_jerk_mps3,error\n";
  for (const auto& c : r.cells) {
    out += c.mode + "," + c.direction + "," + c.phase + "," + fmt(c.push_time_s, "%.3f") + "," +
           fmt(c.threshold.survived, "%.4f") + "," + fmt(c.threshold.failed, "%.4f") + "," +
           std::to_string(c.threshold.trials) + "," + (c.threshold.below_minimum ? "1" : "0") + "," +
           (c.threshold.above_maximum ? "1" : "0") + "," + fmt(1000 * c.at_threshold.tracking_rms_m, "%.2f") + "," +
           fmt(c.at_threshold.peak_com_jerk, "%.3f") + "," + csv_text(c.threshold.error) + "\n";
  }
  return out;
}

std::string summary_markdown(const PushBenchmarkConfig& c, const PushBenchmarkResult& r) {
  std::ostringstream md;
  md << "Largest impulse survived (N*s; " << fmt(c.push_duration_s) << " s push at trunk point (" << c.push_point_m[0]
     << ", " << c.push_point_m[1] << ", " << c.push_point_m[2] << ") m, no fall for " << fmt(c.survive_s)
     << " s after it; bisection to " << fmt(100 * c.bisection.tolerance) << " %; walking " << c.walk_command
     << " unless standing)\n";
  auto cell_of = [&](const std::string& m, const std::string& d, const std::string& p) -> const PushCell* {
    for (const auto& cell : r.cells)
      if (cell.mode == m && cell.direction == d && cell.phase == p) return &cell;
    return nullptr;
  };
  for (const auto& d : c.directions) {
    md << "\n### push " << d << "\n\n| phase |";
    for (const auto& m : c.modes) md << ' ' << m << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < c.modes.size(); ++i) md << "---|";
    md << '\n';
    for (const auto& p : c.phases) {
      md << "| " << p << " |";
      for (const auto& m : c.modes) {
        const PushCell* cell = cell_of(m, d, p);
        if (!cell || !cell->threshold.error.empty()) md << " error |";
        else if (cell->threshold.below_minimum) md << " < " << fmt(c.bisection.minimum, "%.2f") << " |";
        else if (cell->threshold.above_maximum) md << " > " << fmt(c.bisection.maximum, "%.2f") << " |";
        else md << ' ' << fmt(cell->threshold.survived, "%.3f") << " |";
      }
      md << '\n';
    }
  }
  md << "\nUndisturbed walk (" << fmt(c.reference_walk_s) << " s), foot-relative CoP tracking RMS (mm): ";
  for (const auto& ref : r.references)
    md << ref.mode << ' ' << (ref.error.empty() ? fmt(1000 * ref.tracking_rms_m, "%.1f") : "error") << (ref.fell ? " (fell)" : "")
       << "; ";
  if (!r.comparisons.empty()) {
    md << "\n\nAt " << fmt(c.compare_impulse_Ns) << " N*s, the paper's time (over the " << fmt(c.metrics_window_s)
       << " s after the push):\n\n| mode | direction | survived | foot-relative tracking RMS (mm) | peak COM jerk (m/s^3) |\n|---|---|---|---|---|\n";
    for (const auto& cmp : r.comparisons)
      md << "| " << cmp.mode << " | " << cmp.direction << " | "
         << (cmp.run.ran ? (cmp.run.survived ? "yes" : "no") : "error: " + cmp.run.error) << " | "
         << fmt(1000 * cmp.run.tracking_rms_m, "%.1f") << " | " << fmt(cmp.run.peak_com_jerk, "%.2f") << " |\n";
  }
  if (r.runs_executed + r.runs_cached > 0)
    md << "\n" << r.runs_executed << " runs executed, " << r.runs_cached << " from the cache, in " << fmt(r.wall_s, "%.0f")
       << " s wall time.\n";
  return md.str();
}

std::string plot_thresholds(const PushBenchmarkConfig& c, const PushBenchmarkResult& r, const std::filesystem::path& png) {
  PlotFigure fig;
  fig.title = "Largest push survived (" + fmt(c.push_duration_s) + " s at the trunk, walking " + c.walk_command +
              " m/s,m/s,rad/s; bisection to " + fmt(100 * c.bisection.tolerance) + " %)";
  fig.columns = c.directions.size() > 1 ? 2 : 1;
  fig.width_px = 1200, fig.height_px = c.directions.size() > 2 ? 900 : 500;
  for (const auto& d : c.directions) {
    PlotPanel panel;
    panel.title = "push " + d;
    panel.xlabel = "gait phase at the push";
    panel.ylabel = "impulse survived (N s)";
    panel.xtic_labels = c.phases;
    panel.y_from_zero = true;
    for (const auto& m : c.modes) {
      PlotSeries s;
      s.title = m;
      for (std::size_t i = 0; i < c.phases.size(); ++i) {
        double v = NAN;
        for (const auto& cell : r.cells)
          if (cell.mode == m && cell.direction == d && cell.phase == c.phases[i] && cell.threshold.error.empty())
            v = cell.threshold.survived;
        s.x.push_back(static_cast<double>(i));
        s.y.push_back(v);
      }
      panel.series.push_back(std::move(s));
    }
    fig.panels.push_back(std::move(panel));
  }
  return render_plot(fig, png);
}

std::string references_csv(const PushBenchmarkResult& r) {
  std::string out = "mode,tracking_rms_mm,single_support_rms_mm,double_support_rms_mm,fell,error\n";
  for (const auto& ref : r.references)
    out += ref.mode + "," + fmt(1000 * ref.tracking_rms_m, "%.2f") + "," + fmt(1000 * ref.single_support_rms_m, "%.2f") + "," +
           fmt(1000 * ref.double_support_rms_m, "%.2f") + "," + (ref.fell ? "1" : "0") + "," + csv_text(ref.error) + "\n";
  return out;
}

std::string comparisons_csv(const PushBenchmarkResult& r) {
  std::string out = "mode,direction,ran,survived,tracking_rms_mm,peak_com_jerk_mps3,error\n";
  for (const auto& cmp : r.comparisons)
    out += cmp.mode + "," + cmp.direction + "," + (cmp.run.ran ? "1" : "0") + "," + (cmp.run.survived ? "1" : "0") + "," +
           fmt(1000 * cmp.run.tracking_rms_m, "%.2f") + "," + fmt(cmp.run.peak_com_jerk, "%.3f") + "," +
           csv_text(cmp.run.error) + "\n";
  return out;
}

std::string write_push_results(const PushBenchmarkConfig& c, const PushBenchmarkResult& r, const std::filesystem::path& dir,
                               std::string& warning) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const auto& [name, text] : {std::pair{"push_thresholds.csv", cells_csv(r)}, std::pair{"push_references.csv", references_csv(r)},
                                   std::pair{"push_comparisons.csv", comparisons_csv(r)},
                                   std::pair{"push_summary.md", summary_markdown(c, r)}})
    if (!write_file_whole(dir / name, text)) return "cannot write " + (dir / name).string();
  if (!r.cells.empty()) warning = plot_thresholds(c, r, dir / "push_thresholds.png");
  return {};
}

bool read_push_results(const std::filesystem::path& dir, PushBenchmarkResult& into, std::string& error) {
  std::vector<std::map<std::string, std::string>> cells, refs, cmps;
  if (!read_rows(dir / "push_thresholds.csv", cells, error) || !read_rows(dir / "push_references.csv", refs, error) ||
      !read_rows(dir / "push_comparisons.csv", cmps, error))
    return false;
  try {
    for (auto& row : cells) {
      PushCell cell;
      cell.mode = row.at("mode"), cell.direction = row.at("direction"), cell.phase = row.at("phase");
      cell.push_time_s = to_number(row.at("push_time_s"));
      cell.threshold.survived = to_number(row.at("survived_Ns"));
      cell.threshold.failed = to_number(row.at("failed_Ns"));
      cell.threshold.trials = std::atoi(row.at("runs").c_str());
      cell.threshold.below_minimum = row.at("below_minimum") == "1";
      cell.threshold.above_maximum = row.at("above_maximum") == "1";
      cell.threshold.error = row.at("error");
      cell.at_threshold.tracking_rms_m = to_number(row.at("tracking_rms_mm")) / 1000;
      cell.at_threshold.peak_com_jerk = to_number(row.at("peak_com_jerk_mps3"));
      into.cells.push_back(cell);
    }
    for (auto& row : refs) {
      ModeReference ref;
      ref.mode = row.at("mode");
      ref.tracking_rms_m = to_number(row.at("tracking_rms_mm")) / 1000;
      ref.single_support_rms_m = to_number(row.at("single_support_rms_mm")) / 1000;
      ref.double_support_rms_m = to_number(row.at("double_support_rms_mm")) / 1000;
      ref.fell = row.at("fell") == "1";
      ref.error = row.at("error");
      into.references.push_back(ref);
    }
    for (auto& row : cmps) {
      ComparisonRun cmp;
      cmp.mode = row.at("mode"), cmp.direction = row.at("direction");
      cmp.run.ran = row.at("ran") == "1", cmp.run.survived = row.at("survived") == "1";
      cmp.run.tracking_rms_m = to_number(row.at("tracking_rms_mm")) / 1000;
      cmp.run.peak_com_jerk = to_number(row.at("peak_com_jerk_mps3"));
      cmp.run.error = row.at("error");
      into.comparisons.push_back(cmp);
    }
  } catch (const std::out_of_range&) {
    error = dir.string() + ": a results file lacks a column";
    return false;
  }
  return true;
}

PushBenchmarkResult merge_push_results(const PushBenchmarkConfig& c, const PushBenchmarkResult& parts) {
  PushBenchmarkResult out;
  for (const auto& m : c.modes) {
    for (const auto& ref : parts.references)
      if (ref.mode == m) {
        out.references.push_back(ref);
        break;
      }
    for (const auto& cmp : parts.comparisons)
      if (cmp.mode == m) out.comparisons.push_back(cmp);
    if (!c.measure_cells) continue;
    for (const auto& d : c.directions)
      for (const auto& p : c.phases) {
        PushCell cell{m, d, p, NAN, {}, {}};
        cell.threshold.error = "not measured";
        for (const auto& have : parts.cells)
          if (have.mode == m && have.direction == d && have.phase == p) cell = have;
        out.cells.push_back(cell);
      }
  }
  return out;
}

}  // namespace darwin::experiment
