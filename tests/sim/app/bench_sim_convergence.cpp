// bench_sim_convergence: how much do the ODE solver settings move a closed-loop walk? darwin-walk walks
// darwin-sim's ODE robot (lockstep, fixed seed) forward, sideways and turning, once per QuickStep
// iteration count of a ladder, at further settings (default: the plant's default solver, dWorldStep, at
// 1 ms and at 0.5 ms) and once at a reference (default: QuickStep at 200 iterations). Every
// figure comes from darwin-sim's ground-truth log, compared with the reference run row by row (same t):
// distance and heading reached, CoP trace, stance-knee and stance-hip-roll torques; plus falls,
// darwin-walk's exit code and darwin-sim's own physics cost (us per step). Prints a table; asserts
// nothing (a bench, not a ctest test) except in --smoke, which CI runs to prove the bench still works.
//   bench_sim_convergence [--iterations 10,15,20,30,60] [--settings dantzig,dantzig@0.5]
//                         [--reference quickstep:200]
//                         [--walks forward,sideways,turn] [--duration S] [--extra-sim-arg ARG]...
//                         [--csv FILE] [--smoke]
// Exit: 0 table printed, 1 a run produced no data (or, with --smoke, any run not clean), 2 bad arguments.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "sim_process.hpp"
#include "darwin/experiment/run_table.hpp"

namespace {

using darwin::sim::apptest::Clock;
using darwin::sim::apptest::Process;
using darwin::sim::apptest::SimProcess;
using darwin::experiment::Table;
using darwin::experiment::Progress;
using darwin::experiment::progress;
using darwin::experiment::fell;
using darwin::experiment::read_csv;
using namespace std::chrono_literals;

// Acceptance bounds of a setting against the reference.
constexpr double kMaxDistancePct = 2.0, kMaxHeadingRad = 0.05, kMaxCopMm = 5.0;

// ---- ground truth -----------------------------------------------------------------------------

// Row pairs (run, reference) with the same t. Both logs have one row per 10 ms control period, but a
// run that fell or stopped early is shorter, so pair by time rather than by index.
std::vector<std::pair<std::size_t, std::size_t>> align(const Table& run, const Table& ref) {
  auto key = [](double t) { return std::llround(t * 1e4); };  // t is logged with 4 decimals
  std::unordered_map<long long, std::size_t> ref_row;
  const auto& tr = ref.col("t");
  for (std::size_t j = 0; j < tr.size(); ++j) ref_row.emplace(key(tr[j]), j);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  const auto& t = run.col("t");
  for (std::size_t i = 0; i < t.size(); ++i)
    if (const auto it = ref_row.find(key(t[i])); it != ref_row.end()) pairs.emplace_back(i, it->second);
  return pairs;
}

struct TraceDiff {
  double cop_mm = NAN;      // world frame: includes how far the two robots have drifted apart
  double cop_rel_mm = NAN;  // relative to the robot (trunk origin, heading frame): the drift removed
  double knee_nm = NAN, hip_roll_nm = NAN;
  long cop_rows = 0, torque_rows = 0;
};

TraceDiff trace_diff(const Table& run, const Table& ref) {
  TraceDiff d;
  const auto pairs = align(run, ref);
  const auto &ax = run.col("cop_x"), &ay = run.col("cop_y"), &bx = ref.col("cop_x"), &by = ref.col("cop_y");
  const auto &rx = run.col("base_x"), &ry = run.col("base_y"), &ryaw = run.col("yaw");
  const auto &fx = ref.col("base_x"), &fy = ref.col("base_y"), &fyaw = ref.col("yaw");
  // The CoP in the robot's own frame: from the trunk origin, rotated into the trunk's heading.
  using darwin::experiment::in_heading_frame;
  double sum = 0, sum_rel = 0;
  for (auto [i, j] : pairs) {
    if (std::isnan(ax[i]) || std::isnan(ay[i]) || std::isnan(bx[j]) || std::isnan(by[j])) continue;  // no contact
    sum += std::pow(ax[i] - bx[j], 2) + std::pow(ay[i] - by[j], 2);
    const auto [ux, uy] = in_heading_frame(ax[i], ay[i], rx[i], ry[i], ryaw[i]);
    const auto [vx, vy] = in_heading_frame(bx[j], by[j], fx[j], fy[j], fyaw[j]);
    sum_rel += std::pow(ux - vx, 2) + std::pow(uy - vy, 2);
    ++d.cop_rows;
  }
  if (d.cop_rows) {
    d.cop_mm = 1000 * std::sqrt(sum / static_cast<double>(d.cop_rows));
    d.cop_rel_mm = 1000 * std::sqrt(sum_rel / static_cast<double>(d.cop_rows));
  }

  // The stance leg is chosen from the reference so that both runs are compared on the same joint.
  const auto &fl = ref.col("force_l"), &fr = ref.col("force_r");
  const auto &knee_l = run.col("tau_L_KNEE"), &knee_r = run.col("tau_R_KNEE");
  const auto &roll_l = run.col("tau_L_HIP_ROLL"), &roll_r = run.col("tau_R_HIP_ROLL");
  const auto &ref_knee_l = ref.col("tau_L_KNEE"), &ref_knee_r = ref.col("tau_R_KNEE");
  const auto &ref_roll_l = ref.col("tau_L_HIP_ROLL"), &ref_roll_r = ref.col("tau_R_HIP_ROLL");
  double knee = 0, roll = 0;
  for (auto [i, j] : pairs) {
    if (!(fl[j] != fr[j])) continue;  // equal (both feet in the air) or NaN: no stance leg
    const bool left = fl[j] > fr[j];
    knee += std::pow((left ? knee_l[i] : knee_r[i]) - (left ? ref_knee_l[j] : ref_knee_r[j]), 2);
    roll += std::pow((left ? roll_l[i] : roll_r[i]) - (left ? ref_roll_l[j] : ref_roll_r[j]), 2);
    ++d.torque_rows;
  }
  if (d.torque_rows) {
    d.knee_nm = std::sqrt(knee / static_cast<double>(d.torque_rows));
    d.hip_roll_nm = std::sqrt(roll / static_cast<double>(d.torque_rows));
  }
  return d;
}

// ---- one closed-loop run ------------------------------------------------------------------------

enum class Axis { Forward, Left, Heading };

struct Walk {
  std::string name, command;  // command: VX,VY,WZ for darwin-walk --walk
  Axis axis;                  // the commanded direction, compared in %
};

const std::vector<Walk> kWalks{{"forward", "0.1,0,0", Axis::Forward},
                               {"sideways", "0,0.05,0", Axis::Left},
                               {"turn", "0,0,0.3", Axis::Heading}};

double along(const Progress& p, Axis a) { return a == Axis::Forward ? p.forward : a == Axis::Left ? p.left : p.heading; }
const char* axis_name(Axis a) { return a == Axis::Forward ? "forward" : a == Axis::Left ? "left" : "heading"; }

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

struct Setting {
  std::string solver;   // quickstep | dantzig
  int iterations = 0;   // quickstep only
  double step_ms = 0;   // physics step; 0 = darwin-sim's default (1 ms)
  std::string label() const {
    std::string l = solver == "dantzig" ? "dantzig" : "quickstep " + std::to_string(iterations);
    if (step_ms > 0) l += " @" + fmt("%g", step_ms) + " ms";
    return l;
  }
  // The same setting with a finer step or twice the iterations: what a converged result must not notice.
  bool refines(const Setting& o) const {
    if (solver != o.solver) return false;
    const double h = step_ms > 0 ? step_ms : 1.0, oh = o.step_ms > 0 ? o.step_ms : 1.0;
    if (solver == "quickstep" && h == oh) return o.iterations == 2 * iterations;
    return iterations == o.iterations && std::abs(oh - 0.5 * h) < 1e-9;
  }
  bool operator==(const Setting&) const = default;
};

struct Run {
  std::string error;  // the measurement failed (no process, no data): the row has no figures
  std::string note;   // darwin-walk's own complaint when it exited non-zero
  int walk_exit = -1;
  double us_per_step = NAN, wall_s = NAN;
  Table truth;
};

std::string last_line(const std::string& text) {
  std::string last;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) last = line;
  return last;
}

// Parses "darwin-sim: physics: N steps, X us per step" (printed when darwin-sim stops).
double parse_us_per_step(const std::string& sim_stderr) {
  const auto at = sim_stderr.find("darwin-sim: physics: ");
  long steps = 0;
  double us = NAN;
  if (at == std::string::npos || std::sscanf(sim_stderr.c_str() + at, "darwin-sim: physics: %ld steps, %lf us per step", &steps, &us) != 2)
    return NAN;
  return us;
}

Run run_walk(const Walk& walk, const Setting& s, double duration, const std::vector<std::string>& extra) {
  Run r;
  const auto t0 = Clock::now();
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto truth_path = dir / "truth.csv";
  std::vector<std::string> sim_args{"--plant", "ode", "--clock", "lockstep", "--log", truth_path.string(), "--seed", "1",
                                    "--ode-solver", s.solver};
  if (s.solver == "quickstep") sim_args.insert(sim_args.end(), {"--ode-iterations", std::to_string(s.iterations)});
  if (s.step_ms > 0) sim_args.insert(sim_args.end(), {"--ode-step", fmt("%g", s.step_ms)});
  sim_args.insert(sim_args.end(), extra.begin(), extra.end());
  try {
    SimProcess sim(sim_args, /*ideal_lockstep=*/false);
    char walk_arg[64];
    std::snprintf(walk_arg, sizeof walk_arg, "%s@%g", walk.command.c_str(), duration);
    Process w(DARWIN_WALK_EXE, {"--port", sim.link(), "--clock", "lockstep", "--timeout-margin-ms", "200", "--walk", walk_arg},
              dir, "darwin-walk");
    // Lockstep runs a few times faster than real time even with the direct solver; this only catches a hang.
    const auto timeout = std::chrono::milliseconds(static_cast<long>(1000 * (60 + 10 * duration)));
    r.walk_exit = w.wait(timeout);
    if (r.walk_exit == -1) {
      w.signal(SIGKILL);
      w.wait();
      r.error = "darwin-walk did not finish within " + std::to_string(timeout.count() / 1000) + " s";
    } else if (r.walk_exit != 0) {
      r.note = last_line(w.stderr_text().empty() ? w.stdout_text() : w.stderr_text());  // "darwin-walk: ..."
    }
    // SIGINT: darwin-sim flushes its log and prints its physics figures on the way out.
    sim.process().signal(SIGINT);
    const int sim_exit = sim.process().wait(10s);
    const std::string sim_err = sim.process().stderr_text();
    r.us_per_step = parse_us_per_step(sim_err);
    if (sim_exit == -1 && r.error.empty())
      r.error = "darwin-sim did not stop within 10 s of SIGINT";
    else if (sim_exit != 0 && r.error.empty())
      r.error = "darwin-sim exit " + std::to_string(sim_exit) + ": " + last_line(sim_err);
    else if (std::isnan(r.us_per_step) && r.error.empty())
      r.error = "darwin-sim printed no physics figures";
  } catch (const std::exception& e) {  // darwin-sim did not start (e.g. a bad --extra-sim-arg)
    r.error = last_line(e.what());
  }
  r.truth = read_csv(truth_path);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (r.error.empty() && r.truth.rows == 0) r.error = "no ground-truth rows";
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

// ---- the table ----------------------------------------------------------------------------------

struct Row {
  std::string walk, label;
  Setting setting;
  bool is_reference = false;
  Run run;
  Progress p;
  double d_along_pct = NAN, d_heading_rad = NAN;
  TraceDiff diff;
  bool fell = false, meets = false;
  std::string misses;  // which bounds were missed
};

void evaluate(Row& row, const Row& ref, Axis axis) {
  if (!row.run.error.empty()) return;
  try {
    row.p = progress(row.run.truth);
    row.fell = fell(row.run.truth);
    if (!ref.run.error.empty()) {
      row.misses = "no reference";
      return;
    }
    const double a = along(row.p, axis), b = along(ref.p, axis);
    row.d_along_pct = std::abs(b) > 1e-9 ? 100 * (a - b) / std::abs(b) : NAN;
    row.d_heading_rad = row.p.heading - ref.p.heading;
    row.diff = trace_diff(row.run.truth, ref.run.truth);
  } catch (const std::exception& e) {
    row.run.error = e.what();
    return;
  }
  std::vector<std::string> miss;
  if (!(std::abs(row.d_along_pct) <= kMaxDistancePct)) miss.push_back(axis == Axis::Heading ? "heading %" : "distance");
  if (!(std::abs(row.d_heading_rad) <= kMaxHeadingRad)) miss.push_back("heading");
  if (!(row.diff.cop_rel_mm <= kMaxCopMm)) miss.push_back("CoP");
  if (row.fell) miss.push_back("fell");
  if (row.run.walk_exit != 0) miss.push_back("exit");
  row.meets = miss.empty();
  for (const auto& m : miss) row.misses += (row.misses.empty() ? "" : ",") + m;
}

void print_walk(const Walk& walk, double duration, const std::vector<Row>& rows) {
  const char* d_col = walk.axis == Axis::Forward ? "d fwd%" : walk.axis == Axis::Left ? "d left%" : "d head%";
  std::printf("\n%s: --walk %s@%g (compared along: %s)\n", walk.name.c_str(), walk.command.c_str(), duration, axis_name(walk.axis));
  std::printf("%-26s %7s %7s %8s %8s %10s %7s %7s %8s %8s %4s %4s %8s  %s\n", "setting", "fwd m", "left m", "head rad", d_col,
              "d head rad", "CoP mm", "CoPr mm", "knee Nm", "hipR Nm", "fell", "exit", "us/step", "bounds");
  for (const auto& r : rows) {
    if (!r.run.error.empty()) {
      std::printf("%-26s FAILED: %s\n", r.label.c_str(), r.run.error.c_str());
      continue;
    }
    std::string verdict = r.is_reference ? (r.fell || r.run.walk_exit != 0 ? "ref (not clean)" : "ref")
                                         : r.meets ? "yes" : "NO (" + r.misses + ")";
    std::printf("%-26s %7.3f %7.3f %+8.3f %8s %10s %7s %7s %8s %8s %4s %4d %8s  %s\n", r.label.c_str(), r.p.forward, r.p.left,
                r.p.heading, r.is_reference ? "" : fmt("%+.2f", r.d_along_pct).c_str(),
                r.is_reference ? "" : fmt("%+.4f", r.d_heading_rad).c_str(), r.is_reference ? "" : fmt("%.2f", r.diff.cop_mm).c_str(),
                r.is_reference ? "" : fmt("%.2f", r.diff.cop_rel_mm).c_str(),
                r.is_reference ? "" : fmt("%.4f", r.diff.knee_nm).c_str(), r.is_reference ? "" : fmt("%.4f", r.diff.hip_roll_nm).c_str(),
                r.fell ? "yes" : "no", r.run.walk_exit, fmt("%.1f", r.run.us_per_step).c_str(), verdict.c_str());
    if (!r.run.note.empty()) std::printf("%-26s   (%s)\n", "", r.run.note.c_str());
  }
  // Self-convergence: do twice the iterations (QuickStep) or half the step (any solver) still move it?
  bool any = false;
  for (const auto& a : rows)
    for (const auto& b : rows) {
      if (!a.setting.refines(b.setting)) continue;
      any = true;
      if (!a.run.error.empty() || !b.run.error.empty()) {
        std::printf("%s vs %s: no data\n", a.setting.label().c_str(), b.setting.label().c_str());
        continue;
      }
      const double va = along(a.p, walk.axis), vb = along(b.p, walk.axis);
      const double pct = std::abs(vb) > 1e-9 ? 100 * (va - vb) / std::abs(vb) : NAN;
      std::printf("%s vs %s: %s %.4f vs %.4f %s, %+.2f %% (within %.0f %%: %s)\n", a.setting.label().c_str(),
                  b.setting.label().c_str(), axis_name(walk.axis), va, vb, walk.axis == Axis::Heading ? "rad" : "m", pct,
                  kMaxDistancePct, std::abs(pct) <= kMaxDistancePct ? "yes" : "NO");
    }
  if (!any) std::printf("(no setting with its refinement (2N iterations or half the step): no self-convergence line)\n");
}

void write_csv(std::ofstream& out, const std::vector<Row>& rows) {
  out << "walk,setting,solver,iterations,reference,forward_m,left_m,heading_rad,d_along_pct,d_heading_rad,cop_rms_mm,"
         "cop_rel_rms_mm,knee_rms_nm,hip_roll_rms_nm,cop_rows,torque_rows,fell,walk_exit,us_per_step,wall_s,meets_bounds,error\n";
  for (const auto& r : rows) {
    auto num = [](double v) { return fmt("%.6g", v) == "-" ? std::string() : fmt("%.6g", v); };
    std::string err = r.run.error.empty() ? r.run.note : r.run.error;
    for (auto& c : err)
      if (c == ',' || c == '\n') c = ';';
    out << r.walk << ',' << r.label << ',' << r.setting.solver << ',' << (r.setting.solver == "quickstep" ? std::to_string(r.setting.iterations) : "")
        << ',' << (r.is_reference ? 1 : 0) << ',' << num(r.p.forward) << ',' << num(r.p.left) << ',' << num(r.p.heading) << ','
        << num(r.d_along_pct) << ',' << num(r.d_heading_rad) << ',' << num(r.diff.cop_mm) << ',' << num(r.diff.cop_rel_mm) << ',' << num(r.diff.knee_nm) << ','
        << num(r.diff.hip_roll_nm) << ',' << r.diff.cop_rows << ',' << r.diff.torque_rows << ',' << (r.fell ? 1 : 0) << ','
        << r.run.walk_exit << ',' << num(r.run.us_per_step) << ',' << num(r.run.wall_s) << ','
        << (r.is_reference ? "" : r.meets ? "1" : "0") << ',' << err << '\n';
  }
}

// "dantzig", "quickstep:N", either with "@MS" for the physics step (e.g. dantzig@0.5).
std::optional<Setting> parse_setting(const std::string& text) {
  Setting out;
  std::string s = text;
  if (const auto at = s.find('@'); at != std::string::npos) {
    char* end = nullptr;
    out.step_ms = std::strtod(s.c_str() + at + 1, &end);
    if (end == s.c_str() + at + 1 || *end != '\0' || !(out.step_ms >= 0.1 && out.step_ms <= 10.0)) return std::nullopt;
    s.resize(at);
  }
  if (s == "dantzig") {
    out.solver = "dantzig";
    return out;
  }
  if (s.rfind("quickstep:", 0) != 0) return std::nullopt;
  const std::string n = s.substr(10);
  if (n.empty() || n.size() > 4 || n.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  out.solver = "quickstep";
  out.iterations = std::stoi(n);
  if (out.iterations < 1 || out.iterations > 1000) return std::nullopt;
  return out;
}

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "bench_sim_convergence: error: %s\n", msg.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"Closed-loop convergence study of darwin-sim's ODE solver settings (darwin-walk over a pty, lockstep)"};
  std::vector<int> ladder{10, 15, 20, 30, 60};
  // The default plant (dWorldStep, 1 ms) and its half-step check are judged against QuickStep at 200
  // iterations, an independent solver run to convergence; the ladder shows how QuickStep gets there.
  std::string reference_arg = "quickstep:200", csv_path;
  std::vector<std::string> setting_args{"dantzig", "dantzig@0.5"};
  std::vector<std::string> walk_names{"forward", "sideways", "turn"}, extra_raw;
  double duration = 20;
  bool smoke = false;
  cli.add_option("--iterations", ladder, "QuickStep iteration ladder (default 10,15,20,30,60)")
      ->delimiter(',')->check(CLI::Range(1, 1000))->type_name("N,N,...");
  cli.add_option("--settings", setting_args, "further settings after the ladder (default dantzig,dantzig@0.5):\n"
                                             "dantzig or quickstep:N, with @MS for the physics step")
      ->delimiter(',')->type_name("S,S,...");
  cli.add_option("--reference", reference_arg, "the reference (default quickstep:200): a setting as in --settings")
      ->type_name("SETTING");
  auto* walks_opt = cli.add_option("--walks", walk_names, "walks to run (default forward,sideways,turn)")
                        ->delimiter(',')->check(CLI::IsMember({"forward", "sideways", "turn"}))->type_name("W,W,...");
  auto* duration_opt = cli.add_option("--duration", duration, "walking time per run in s (default 20)")
                           ->check(CLI::Range(0.1, 600.0))->type_name("S");
  cli.add_option("--extra-sim-arg", extra_raw, "argument for every darwin-sim, repeatable; split at spaces, so\n"
                                               "--extra-sim-arg '--ode-step 2' passes two arguments")
      ->type_name("ARG");
  cli.add_option("--csv", csv_path, "also write the table as CSV")->type_name("FILE");
  cli.add_flag("--smoke", smoke, "CI check: forward 3 s at the first ladder setting and the reference;\n"
                                 "exit 1 unless both runs are clean and comparable")
      ->excludes(walks_opt)->excludes(duration_opt);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(std::string(e.what()) + " (see --help)");
  }
  const auto reference = parse_setting(reference_arg);
  if (!reference) return usage_error("--reference: '" + reference_arg + "' is not dantzig or quickstep:N (N = 1..1000), @MS optional");
  std::vector<Setting> more;
  for (const auto& a : setting_args) {
    const auto s = parse_setting(a);
    if (!s) return usage_error("--settings: '" + a + "' is not dantzig or quickstep:N (N = 1..1000), @MS optional");
    more.push_back(*s);
  }
  if (ladder.empty()) return usage_error("--iterations: empty ladder");
  std::vector<std::string> extra;
  for (const auto& a : extra_raw) {
    std::istringstream in(a);
    for (std::string w; in >> w;) extra.push_back(w);
  }
  if (smoke) {
    walk_names = {"forward"};
    duration = 3;
    ladder.resize(1);
    more.clear();
  }
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) return usage_error("--csv: cannot write " + csv_path);
  }

  // The settings in ladder order (duplicates dropped), then the reference unless the ladder holds it.
  std::vector<Setting> settings;
  for (int n : ladder)
    if (Setting s{"quickstep", n}; std::find(settings.begin(), settings.end(), s) == settings.end()) settings.push_back(s);
  for (const auto& s : more)
    if (std::find(settings.begin(), settings.end(), s) == settings.end()) settings.push_back(s);
  if (std::find(settings.begin(), settings.end(), *reference) == settings.end()) settings.push_back(*reference);

  std::printf("bench_sim_convergence: darwin-walk --clock lockstep --timeout-margin-ms 200 against darwin-sim --plant ode "
              "--clock lockstep --seed 1");
  for (const auto& a : extra) std::printf(" %s", a.c_str());
  std::printf("\nbounds against the reference: distance along the command (turn: heading) within %.0f %%, heading within "
              "%.2f rad, CoP trace relative to the robot within %.0f mm RMS, no fall, darwin-walk exit 0\n"
              "CoP: RMS over rows with the same t where both have a CoP, world frame (includes the drift between the two\n"
              "runs); CoPr: the same in the robot's frame (from the trunk origin, in its heading); knee/hipR: RMS torque difference of the leg "
              "with the larger foot force in the reference\n",
              kMaxDistancePct, kMaxHeadingRad, kMaxCopMm);
  std::fflush(stdout);

  // Sequential on purpose: a parallel run would share the 2 cores and inflate the us/step figures.
  std::vector<Row> all;
  bool data_missing = false, smoke_failed = false;
  const auto t_start = Clock::now();
  for (const auto& walk : kWalks) {
    if (std::find(walk_names.begin(), walk_names.end(), walk.name) == walk_names.end()) continue;
    std::vector<Row> rows;
    for (const auto& s : settings) {
      Row row;
      row.walk = walk.name;
      row.setting = s;
      row.is_reference = s == *reference;
      row.label = s.label() + (row.is_reference ? " (reference)" : "");
      std::fprintf(stderr, "  %s / %s ...", walk.name.c_str(), row.label.c_str());
      row.run = run_walk(walk, s, duration, extra);
      std::fprintf(stderr, " %.1f s%s\n", row.run.wall_s, row.run.error.empty() ? "" : " FAILED");
      rows.push_back(std::move(row));
    }
    const auto ref = std::find_if(rows.begin(), rows.end(), [](const Row& r) { return r.is_reference; });
    evaluate(*ref, *ref, walk.axis);
    for (auto& r : rows)
      if (!r.is_reference) evaluate(r, *ref, walk.axis);
    print_walk(walk, duration, rows);
    std::fflush(stdout);
    for (auto& r : rows) {
      data_missing |= !r.run.error.empty();
      // The smoke proves the whole chain: both runs clean and a real comparison computed.
      smoke_failed |= !r.run.error.empty() || r.run.walk_exit != 0 || r.fell || std::isnan(r.run.us_per_step) ||
                      (!r.is_reference && (r.diff.cop_rows == 0 || r.diff.torque_rows == 0 || std::isnan(r.d_along_pct)));
      r.run.truth = {};  // the table keeps the figures, not the logs
      all.push_back(std::move(r));
    }
  }
  if (csv.is_open()) write_csv(csv, all);
  std::printf("\n%zu runs in %.0f s\n", all.size(), std::chrono::duration<double>(Clock::now() - t_start).count());
  if (smoke) {
    std::printf("smoke: %s\n", smoke_failed ? "FAILED" : "ok");
    return smoke_failed ? 1 : 0;
  }
  return data_missing ? 1 : 0;
}
