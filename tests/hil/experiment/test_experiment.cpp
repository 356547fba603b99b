#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "darwin/experiment/bisection.hpp"
#include "darwin/experiment/child_process.hpp"
#include "darwin/experiment/paper_experiment.hpp"
#include "darwin/experiment/plot.hpp"
#include "darwin/experiment/push_benchmark.hpp"
#include "darwin/experiment/push_phases.hpp"
#include "darwin/experiment/run_cache.hpp"
#include "darwin/experiment/run_table.hpp"

namespace {

using namespace darwin::experiment;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("darwin-experiment-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(Bisection, BracketsAMonotoneThresholdToTheTolerance) {
  for (double threshold : {0.07, 0.73, 1.0, 3.3}) {
    BisectionOptions o;
    int calls = 0;
    const auto r = bisect_threshold([&](double v) { ++calls; return std::optional<bool>(v <= threshold); }, o);
    EXPECT_TRUE(r.error.empty());
    EXPECT_LE(r.survived, threshold) << threshold;
    EXPECT_GT(r.failed, threshold) << threshold;
    EXPECT_LE(r.failed - r.survived, o.tolerance * r.survived) << threshold;
    EXPECT_EQ(r.trials, calls);
    EXPECT_LT(r.trials, 15);
  }
}

TEST(Bisection, SaysWhenTheThresholdIsOutsideTheRange) {
  BisectionOptions o;
  const auto strong = bisect_threshold([](double) { return std::optional<bool>(true); }, o);
  EXPECT_TRUE(strong.above_maximum);
  EXPECT_EQ(strong.survived, o.maximum);
  const auto weak = bisect_threshold([](double) { return std::optional<bool>(false); }, o);
  EXPECT_TRUE(weak.below_minimum);
  EXPECT_EQ(weak.survived, 0);
}

TEST(Bisection, StopsAtATrialThatCannotRun) {
  const auto r = bisect_threshold([](double v) { return v > 1.2 ? std::nullopt : std::optional<bool>(true); }, {},
                                  [] { return std::string("darwin-sim crashed"); });
  EXPECT_EQ(r.error, "darwin-sim crashed");
  EXPECT_EQ(r.survived, 1.0);
  EXPECT_EQ(r.trials, 2);
}

TEST(Bisection, RefusesNonsenseOptions) {
  BisectionOptions o;
  o.growth = 1.0;
  EXPECT_FALSE(check(o).empty());
  o = {};
  o.start = 100;
  EXPECT_FALSE(bisect_threshold([](double) { return std::optional<bool>(true); }, o).error.empty());
}

// A controller log of a walk: 0.5 s standing, 0.4 s initial shift (double support), then steps of
// 0.1 s double and 0.4 s single support, the right foot swinging first (left stance).
Table synthetic_walk(double seconds) {
  Table t;
  for (int k = 0; k < static_cast<int>(seconds * 100); ++k) {  // 10 ms periods
    double phase = 0, lz = 0, rz = 0;
    if (k >= 50) {
      const int w = k - 90;  // periods since the first single support began
      if (w < 0) phase = 1;
      else {
        phase = w % 50 < 40 ? 2 : 1;
        const bool right_swings = (w / 50) % 2 == 0;
        if (phase == 2) (right_swings ? rz : lz) = 0.02;
      }
    }
    t.columns["t_run"].push_back(3.0 + 0.01 * k), t.columns["phase"].push_back(phase);
    t.columns["foot_l_z"].push_back(lz), t.columns["foot_r_z"].push_back(rz);
    ++t.rows;
  }
  return t;
}

TEST(PushPhases, FindsEachPhaseInsideItsInterval) {
  std::string error;
  const auto phases = find_push_phases(synthetic_walk(8), {}, error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_EQ(phases.size(), push_phase_names().size());
  auto at = [&](const std::string& name) {
    for (const auto& p : phases)
      if (p.name == name) return p;
    ADD_FAILURE() << name;
    return PushPhase{};
  };
  EXPECT_TRUE(at("standing").standing);
  EXPECT_NEAR(at("standing").controller_time, 4.0, 1e-9);
  // The first single support begins at 3.9 s (after 0.5 s standing and 0.4 s shift).
  EXPECT_NEAR(at("paper").controller_time, 3.9 + 1.5, 1e-9);
  // Steady phases begin 2 s after the walk began (3.5 s): steps start at 3.9 + 0.5 n.
  // Left stance (right swings) in steps n = 0, 2, 4: the first after 5.5 s is n = 4, at 5.9 s.
  EXPECT_NEAR(at("ss_left_early").controller_time, 5.9 + 0.08, 1e-9);
  EXPECT_NEAR(at("ss_left_mid").controller_time, 5.9 + 0.2, 1e-9);
  EXPECT_NEAR(at("ss_left_late").controller_time, 5.9 + 0.32, 1e-9);
  // Right stance next, step n = 5 at 6.4 s; the first double support after 5.5 s is 5.8 .. 5.9 s.
  EXPECT_NEAR(at("ss_right_mid").controller_time, 6.4 + 0.2, 1e-9);
  EXPECT_NEAR(at("double_support").controller_time, 5.85, 1e-9);
  EXPECT_FALSE(at("ss_left_mid").standing);
}

TEST(PushPhases, RefusesAWalkTooShortOrWithoutColumns) {
  std::string error;
  EXPECT_TRUE(find_push_phases(synthetic_walk(2.5), {}, error).empty());
  EXPECT_NE(error.find("too short"), std::string::npos) << error;
  Table no_columns;
  error.clear();
  EXPECT_TRUE(find_push_phases(no_columns, {}, error).empty());
  EXPECT_NE(error.find("no column"), std::string::npos) << error;
}

TEST(PeakComJerk, IsExactOnACubicAndIgnoresRowsOutsideTheWindow) {
  Table truth;
  for (int i = 0; i < 300; ++i) {
    const double t = 0.01 * i;
    truth.columns["t"].push_back(t);
    truth.columns["com_x"].push_back(2.0 * t * t * t);                  // jerk 12
    truth.columns["com_y"].push_back(t < 2.0 ? 0.0 : 50 * std::pow(t - 2, 3));  // jerk 300, after 2 s only
    ++truth.rows;
  }
  EXPECT_NEAR(peak_com_jerk(truth, 0.0, 1.8), 12.0, 1e-6);
  EXPECT_GT(peak_com_jerk(truth, 0.0, 3.0), 250.0);
  EXPECT_TRUE(std::isnan(peak_com_jerk(truth, 0.0, 0.05)));
}

// Ground truth for synthetic_walk(8): each swing foot carries 25 N until 30 ms into its single support
// (the first half is not searched), shows a 4 N blip 100 ms before the plan puts it down, then lands
// at planned + offset (offsets -50, 0, +20, -10 ms by turn; step 5 never lands) with its sole pitched
// -0.01 (n + 1) rad.
Table synthetic_landings(const Table& controller) {
  Table t;
  const double offsets[] = {-0.05, 0.0, 0.02, -0.01};
  for (int i = 1; i <= 800; ++i) {
    const double now = 3.0 + 0.01 * i;
    double force[2] = {25, 25}, pitch[2] = {0, 0};
    for (int n = 0; n < 15; ++n) {
      const double start = 3.9 + 0.5 * n, planned = start + 0.4 + 0.01;
      const int swing = n % 2 == 0 ? 1 : 0;  // the right foot swings first
      if (now < start + 0.01 - 1e-9 || now >= start + 0.5 + 0.01 - 1e-9) continue;  // this step's rows
      const double landing = planned + offsets[n % 4];
      if (now < start + 0.03) continue;  // still loaded as it lifts
      pitch[swing] = -0.01 * (n + 1);
      if (std::abs(now - (planned - 0.1)) < 1e-6) force[swing] = 4;
      else force[swing] = n != 5 && now >= landing - 1e-9 ? 20 : 0;
    }
    t.columns["t"].push_back(now);
    t.columns["force_l"].push_back(force[0]), t.columns["force_r"].push_back(force[1]);
    t.columns["sole_lpitch"].push_back(pitch[0]), t.columns["sole_rpitch"].push_back(pitch[1]);
    t.columns["sole_lroll"].push_back(0.0), t.columns["sole_rroll"].push_back(0.001);
    ++t.rows;
  }
  (void)controller;
  return t;
}

TEST(TouchdownTiming, MeasuresEachStepAgainstTheEndOfSingleSupport) {
  const Table controller = synthetic_walk(8);
  const Table truth = synthetic_landings(controller);
  const auto r = touchdown_timing(truth, controller);
  // Steps 0..13 end inside the log; step 5 never lands.
  ASSERT_EQ(r.count(), 13);
  EXPECT_EQ(r.missed, 1);
  EXPECT_NEAR(r.steps[0].planned_t, 4.31, 1e-9);  // first double-support row 4.30 + one period
  EXPECT_EQ(r.steps[0].foot, 1);
  EXPECT_EQ(r.steps[1].foot, 0);
  EXPECT_NEAR(r.steps[0].dt_s, -0.05, 1e-9);
  EXPECT_NEAR(r.steps[1].dt_s, 0.0, 1e-9);
  EXPECT_NEAR(r.steps[2].dt_s, 0.02, 1e-9);
  EXPECT_NEAR(r.steps[2].pitch_rad, -0.03, 1e-12);
  EXPECT_NEAR(r.steps[0].roll_rad, 0.001, 1e-12);
  // dt: four of -50 ms, three each of -10, 0 and +20: the median is -10 ms.
  EXPECT_NEAR(r.median_dt_s, -0.01, 1e-9);
  EXPECT_NEAR(r.min_dt_s, -0.05, 1e-9);
  EXPECT_NEAR(r.max_dt_s, 0.02, 1e-9);
  EXPECT_NEAR(r.min_pitch_rad, -0.14, 1e-12);
  EXPECT_NEAR(r.max_pitch_rad, -0.01, 1e-12);
  // The threshold decides: at 3 N the 4 N blip 100 ms early is the contact.
  const auto low = touchdown_timing(truth, controller, 3.0);
  EXPECT_NEAR(low.min_dt_s, -0.1, 1e-9);
  EXPECT_EQ(low.missed, 0);
}

TEST(RunCache, KeepsAResultByItsWholeKeyAndIgnoresAHalfWrittenOne) {
  const auto dir = fresh_dir("cache");
  RunCache cache(dir);
  std::string error;
  ASSERT_TRUE(cache.put("mode=fuzzy|impulse=0.8", {{"survived", "1"}}, error)) << error;
  const auto hit = cache.get("mode=fuzzy|impulse=0.8");
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->at("survived"), "1");
  EXPECT_FALSE(cache.get("mode=fuzzy|impulse=0.9"));
  // A file cut short by a crash (no completion mark) is a miss, not a result.
  std::ofstream(cache.path_of("mode=gyro")) << "key=mode=gyro\nsurvived=1\n";
  EXPECT_FALSE(cache.get("mode=gyro"));
  EXPECT_FALSE(RunCache({}).get("mode=fuzzy|impulse=0.8"));
  EXPECT_EQ(hash_hex("abc"), hash_hex("abc"));
  EXPECT_NE(hash_hex("abc"), hash_hex("abd"));
}

TEST(Plot, RendersAPngAndKeepsItsScript) {
  const auto dir = fresh_dir("plot");
  PlotFigure f;
  f.title = "two \"quoted\" panels";
  f.columns = 2;
  for (const char* name : {"x", "y"}) {
    PlotPanel p;
    p.title = name, p.xlabel = "t (s)", p.ylabel = "m";
    p.series.push_back({"ramp", {0, 1, 2}, {0, 1, NAN}, {}, "lines"});
    p.series.push_back({"steps", {0, 1, 2}, {1, 0, 1}, {}, "steps"});
    f.panels.push_back(p);
  }
  const auto png = dir / "figure.png";
  ASSERT_EQ(render_plot(f, png), "");
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(png), 5000u);  // axes, labels and lines, not an empty canvas
  EXPECT_TRUE(std::filesystem::exists(dir / "figure.gp"));
  EXPECT_NE(render_plot(f, dir / "other.png", "no-such-gnuplot").find("gnuplot-nox"), std::string::npos);
  EXPECT_NE(render_plot(PlotFigure{}, dir / "empty.png"), "");
}

#ifdef DARWIN_SIM_EXE
// End to end on one cell: a sideways push at the paper's time in gyro mode. The second sweep finds every
// run in the cache and gives the same threshold without running anything.
TEST(PushBenchmark, OneCellMeasuredThenResumedFromTheCache) {
  const auto dir = fresh_dir("sweep");
  PushBenchmarkConfig c;
  c.sim_exe = DARWIN_SIM_EXE, c.walk_exe = DARWIN_WALK_EXE;
  c.base_scenario = std::filesystem::path(DARWIN_ASSETS_DIR) / "scenarios" / "push-sideways.yaml";
  c.modes = {"gyro"}, c.directions = {"+y"}, c.phases = {"paper"};
  c.bisection.tolerance = 0.3, c.compare_impulse_Ns = 0, c.reference_walk_s = 7.0;
  c.work_dir = dir / "runs", c.cache_dir = dir / "cache";
  ASSERT_EQ(check(c), "");
  const auto first = run_push_benchmark(c);
  ASSERT_EQ(first.error, "");
  ASSERT_EQ(first.cells.size(), 1u);
  const auto& cell = first.cells[0];
  EXPECT_EQ(cell.threshold.error, "");
  EXPECT_GT(cell.threshold.survived, 0.2);  // a walking DARwIn-OP survives a small sideways shove
  EXPECT_GT(cell.threshold.failed, cell.threshold.survived);
  EXPECT_LT(cell.threshold.failed, c.bisection.maximum);  // and falls at some impulse below 8 N*s
  EXPECT_GT(first.runs_executed, 2);
  EXPECT_TRUE(std::isfinite(cell.at_threshold.peak_com_jerk));
  EXPECT_TRUE(std::isfinite(cell.at_threshold.tracking_rms_m));
  const auto second = run_push_benchmark(c);
  ASSERT_EQ(second.error, "");
  EXPECT_EQ(second.runs_cached, cell.threshold.trials);
  EXPECT_EQ(second.runs_executed, 1);  // only the undisturbed reference walk (its phases are not cached)
  EXPECT_EQ(second.cells[0].threshold.survived, cell.threshold.survived);
  EXPECT_EQ(second.cells[0].threshold.failed, cell.threshold.failed);
  std::filesystem::remove_all(dir);
}

// The paper's figures from a short walk: every figure has its PNG and the CSV behind it, and the CSVs
// hold what the figures claim (the preview gains decay towards zero, the fuzzy surface is the crisp
// gain times the rule scale at the centre, the pushed walk's data cover the push).
TEST(PaperExperiment, WritesEveryFigureAndTheDataBehindIt) {
  const auto dir = fresh_dir("paper");
  PaperExperimentConfig c;
  c.sim_exe = DARWIN_SIM_EXE, c.walk_exe = DARWIN_WALK_EXE;
  c.base_scenario = std::filesystem::path(DARWIN_ASSETS_DIR) / "scenarios" / "push-sideways.yaml";
  c.out_dir = dir;
  c.walk_s = 5.0;
  ASSERT_EQ(check(c), "");
  const auto r = run_paper_experiment(c);
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.figures.size(), 7u);
  for (const auto& f : r.figures) {
    EXPECT_EQ(f.error, "") << f.name;
    EXPECT_GT(std::filesystem::file_size(f.png), 5000u) << f.name;
    EXPECT_GT(read_csv(f.csv).rows, 10u) << f.name;
  }
  const auto gains = read_csv(dir / "fig5_preview_gains.csv");
  EXPECT_LT(std::abs(gains.col("gp").back()), 0.01 * std::abs(gains.col("gp").front()));
  const auto surface = read_csv(dir / "fig8_fuzzy_surface.csv");
  double centre = NAN;
  for (std::size_t i = 0; i < surface.rows; ++i)
    if (surface.col("a_x")[i] == 0 && surface.col("a_y")[i] == 0) centre = surface.col("u_s_x")[i];
  EXPECT_GT(centre, 0);  // a positive gain opposes the error
  // Fig. 6: on the cart-table model the preview controller's ZMP stays within 1 cm of the reference
  // once the first second of the walk has passed.
  const auto cart = read_csv(dir / "fig6_cart_table.csv");
  double worst = 0;
  for (std::size_t i = 0; i < cart.rows; ++i)
    if (cart.col("t_s")[i] > cart.col("t_s")[0] + 1.0)
      for (const char* axis : {"x", "y"})
        worst = std::max(worst, std::abs(cart.col(std::string("zmp_model_") + axis)[i] - cart.col(std::string("zmp_ref_") + axis)[i]));
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(worst, 0.01);
  const auto pushed = read_csv(dir / "fig11_push_preview.csv");
  EXPECT_GT(pushed.col("t_s").back(), 4.5);  // the walk reaches past the push (about 4.4 s)
  EXPECT_NE(r.figures[6].title.find("push +y 0.8 N s"), std::string::npos) << r.figures[6].title;
  PaperExperimentConfig bad = c;
  bad.push_direction = "sideways";
  EXPECT_NE(check(bad).find("sideways"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// A sweep split into jobs (--emit-jobs), run through GNU parallel and merged (collect) gives the same
// table as the sweep run in one process.
TEST(PushBenchmark, SplitThroughGnuParallelGivesTheSameTable) {
  if (std::system("command -v parallel > /dev/null") != 0) GTEST_SKIP() << "GNU parallel is not installed (.ci/install-deps installs it)";
  const auto dir = fresh_dir("split");
  const std::string exe = DARWIN_EXPERIMENT_EXE;
  const std::string grid = " push --modes gyro --directions +y --phases paper,ss_left_mid --tolerance 0.3 --compare-impulse 0.8";
  ASSERT_EQ(std::system((exe + grid + " --jobs 2 --out " + (dir / "direct").string() + " > /dev/null 2>&1").c_str()), 0);
  const auto jobs = dir / "jobs.txt";
  ASSERT_EQ(std::system((exe + grid + " --out " + (dir / "split").string() + " --emit-jobs " + jobs.string() + " 2> /dev/null").c_str()), 0);
  int lines = 0;
  {
    std::ifstream in(jobs);
    for (std::string l; std::getline(in, l);) ++lines;
  }
  EXPECT_EQ(lines, 3);  // two cells and the comparison
  ASSERT_EQ(std::system(("parallel --jobs 2 < " + jobs.string() + " 2> /dev/null").c_str()), 0);
  ASSERT_EQ(std::system((exe + " collect " + (dir / "split").string() + " > /dev/null 2>&1").c_str()), 0);
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  for (const char* file : {"push_thresholds.csv", "push_comparisons.csv", "push_references.csv"}) {
    const auto direct = slurp(dir / "direct" / file);
    EXPECT_GT(direct.size(), 60u) << file;
    EXPECT_EQ(direct, slurp(dir / "split" / file)) << file;
  }
  // collect on a folder that is not a sweep: one clear line, non-zero exit.
  EXPECT_NE(std::system((exe + " collect " + dir.string() + " > /dev/null 2>&1").c_str()), 0);
  std::filesystem::remove_all(dir);
}

// Bad input to the tool: one clear line on stderr and a non-zero exit, nothing run.
TEST(DarwinExperiment, RefusesBadInputWithOneLine) {
  const auto dir = fresh_dir("bad-input");
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases{
      {{"push", "--phases", "mid_air", "--out", (dir / "a").string()}, "mid_air"},
      {{"push", "--directions", "up", "--out", (dir / "b").string()}, "up"},
      {{"push", "--tolerance", "2", "--out", (dir / "c").string()}, "--tolerance"},
      {{"push", "--modes", "telepathy", "--phases", "paper", "--directions", "+y", "--out", (dir / "d").string()}, "telepathy"},
      {{"push", "--out", "/proc/no-such-place/out"}, "/proc/no-such-place"},
      {{"collect", dir.string()}, "sweep.args"},
      {{"paper", "--push-direction", "down"}, "--push-direction"},
      {{"fly"}, "subcommand"},
  };
  for (const auto& c : cases) {
    ChildProcess p(DARWIN_EXPERIMENT_EXE, c.args, dir, "tool");
    ASSERT_TRUE(p.ok());
    const int rc = p.wait(std::chrono::seconds(60));
    const auto err = p.stderr_text();
    EXPECT_NE(rc, 0) << c.says;
    EXPECT_NE(rc, -1) << c.says << ": did not finish";
    EXPECT_NE(err.find(c.says), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  std::filesystem::remove_all(dir);
}

TEST(PushBenchmark, RefusesAMissingProgramOrAnUnknownPhase) {
  PushBenchmarkConfig c;
  c.sim_exe = "/nonexistent/darwin-sim", c.walk_exe = DARWIN_WALK_EXE;
  c.base_scenario = std::filesystem::path(DARWIN_ASSETS_DIR) / "scenarios" / "push-sideways.yaml";
  c.work_dir = "/tmp";
  EXPECT_NE(check(c).find("no such program"), std::string::npos);
  c.sim_exe = DARWIN_SIM_EXE;
  c.phases = {"mid_air"};
  EXPECT_NE(check(c).find("mid_air"), std::string::npos);
  c.phases = {"paper"};
  c.directions = {"up"};
  EXPECT_NE(check(c).find("up"), std::string::npos);
}
#endif

}  // namespace
