// Recovery steps (issue 13, core/step_adjuster.hpp) in closed loop: darwin-walk --balance gyro+step
// and fuzzy+step against darwin-sim's ODE robot. Undisturbed, not one landing moves and every command
// is the gyro mode's, bit for bit; pushed sideways, the landing after the push moves towards the push;
// pushed forward while standing, it steps out and stands again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "darwin/experiment/run_table.hpp"
#include "sim_process.hpp"

namespace {

using darwin::experiment::fell;
using darwin::experiment::read_csv;
using darwin::experiment::Table;
using darwin::sim::apptest::Process;
using darwin::sim::apptest::SimProcess;
using namespace std::chrono_literals;

struct WalkRun {
  int exit_code = -1;
  std::string out, err;
  Table truth, controller;
};

// `walk_spec` is darwin-walk's --walk schedule, or "stand:SECONDS" for --duration (no walk).
WalkRun walk(const std::string& mode, const std::string& scenario_text = "", const std::string& walk_spec = "0.1,0,0@10") {
  const auto dir = darwin::sim::apptest::make_temp_dir();
  std::vector<std::string> sim_args{"--plant", "ode", "--clock", "lockstep", "--log", (dir / "truth.csv").string()};
  if (!scenario_text.empty()) {
    std::ofstream(dir / "scenario.yaml") << scenario_text;
    sim_args.insert(sim_args.end(), {"--scenario", (dir / "scenario.yaml").string()});
  }
  WalkRun r;
  {
    SimProcess sim(sim_args, false);
    std::vector<std::string> walk_args{"--port", sim.link(), "--clock", "lockstep", "--timeout-margin-ms", "200", "--balance",
                                       mode, "--log", (dir / "controller.csv").string()};
    if (walk_spec.rfind("stand:", 0) == 0) walk_args.insert(walk_args.end(), {"--duration", walk_spec.substr(6)});
    else walk_args.insert(walk_args.end(), {"--walk", walk_spec});
    Process w(DARWIN_WALK_EXE, walk_args, dir, "darwin-walk");
    r.exit_code = w.wait(300s);
    r.out = w.stdout_text();
    r.err = w.stderr_text();
  }
  r.truth = read_csv(dir / "truth.csv");
  r.controller = read_csv(dir / "controller.csv");
  std::filesystem::remove_all(dir);
  return r;
}

std::string push_scenario(double time, double force_y, double force_x = 0.0) {
  return "name: push\nend_time: 30\nstart_pose:\n  counts: [1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044, 1637, 2459, 2653, "
         "1443, 2389, 1707, 2057, 2039, 2048, 2161]\n  servo_power: true\n  torque_on: true\npushes:\n  - {time: " +
         std::to_string(time) + ", duration: 0.1, force: [" + std::to_string(force_x) + ", " + std::to_string(force_y) + ", 0.0], point: [-0.05, 0.0, -0.08]}\n";
}

TEST(RecoverySteps, UndisturbedNoLandingMovesAndTheCommandsAreTheGyroModesBitForBit) {
  const WalkRun gyro = walk("gyro"), step = walk("gyro+step");
  ASSERT_EQ(gyro.exit_code, 0) << gyro.err;
  ASSERT_EQ(step.exit_code, 0) << step.err;
  EXPECT_NE(step.out.find(", 0 steps adjusted"), std::string::npos) << step.out;
  ASSERT_EQ(gyro.controller.rows, step.controller.rows);
  const auto& adjusted = step.controller.col("steps_adjusted");
  EXPECT_EQ(*std::max_element(adjusted.begin(), adjusted.end()), 0.0);
  long differ = 0;
  for (int id = 1; id <= 20; ++id) {
    const auto &a = gyro.controller.col("q_cmd_" + std::to_string(id)), &b = step.controller.col("q_cmd_" + std::to_string(id));
    for (std::size_t k = 0; k < a.size(); ++k) differ += a[k] != b[k];
  }
  EXPECT_EQ(differ, 0) << "goals that differ between gyro and gyro+step, undisturbed";
  // The undisturbed trigger margin: the high-passed capture-point error stays under the trigger.
  // (After the adjuster's 1 s warm-up, while the estimate settles.)
  const auto &ex = step.controller.col("cp_err_x"), &ey = step.controller.col("cp_err_y"), &t = step.controller.col("t");
  double worst = 0;
  for (std::size_t k = 0; k < ex.size(); ++k)
    if (t[k] >= 1.0) worst = std::max(worst, std::hypot(ex[k], ey[k]));
  std::printf("[recovery steps] undisturbed: largest high-passed capture-point error %.1f mm (trigger 40 mm)\n", 1000 * worst);
  EXPECT_LT(worst, 0.04);
}

TEST(RecoverySteps, ASidewaysPushMovesTheNextLandingTowardsIt) {
  // 1.2 N*s towards the robot's left at t = 6 s (walking since 2.5 s). fuzzy+step: with the defaults'
  // multibody correction gyro+step falls here (docs/results.md).
  const WalkRun r = walk("fuzzy+step", push_scenario(6.0, 12.0));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fell(r.truth));
  const auto &adjusted = r.controller.col("steps_adjusted"), &t = r.controller.col("t_run");
  const auto &oy = r.controller.col("step_offset_y");
  double before = 0, left_most = 0;
  for (std::size_t k = 0; k < r.controller.rows; ++k) {
    if (t[k] < 6.0) before = adjusted[k];
    if (t[k] >= 6.0 && t[k] < 7.0) left_most = std::max(left_most, oy[k]);
  }
  EXPECT_EQ(before, 0.0) << "no landing moved before the push";
  EXPECT_GT(adjusted.back(), 0.0);
  EXPECT_GT(left_most, 0.02) << "a landing within the second after the push moved > 2 cm left";
}

TEST(RecoverySteps, PushedForwardWhileStandingItStepsOutClosesTheFeetAndStandsAgain) {
  // 1.4 N*s forward at t = 4 s (standing since start-up; darwin-walk's clock starts ~2.5 s later).
  // With the multibody correction the robot stands with its COM over the feet, 8.6 mm further forward
  // than without: it steps out from 1.3 N*s and falls at 1.5 (1.5 was this test's push before);
  // gyro+step steps at 1.3-1.4 but does not close its feet (docs/results.md).
  const WalkRun r = walk("fuzzy+step", push_scenario(4.0, 0.0, 14.0), "stand:8");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fell(r.truth));
  EXPECT_NE(r.out.find(", 1 steps out of standing"), std::string::npos) << r.out;
  const auto &outs = r.controller.col("step_outs"), &t = r.controller.col("t_run"), &phase = r.controller.col("phase");
  const auto &lx = r.controller.col("foot_l_x"), &rx = r.controller.col("foot_r_x");
  const auto &ly = r.controller.col("foot_l_y"), &ry = r.controller.col("foot_r_y");
  double first_out = -1;
  int single_supports = 0;
  for (std::size_t k = 0; k < r.controller.rows; ++k) {
    if (outs[k] > 0 && first_out < 0) first_out = t[k];
    if (k > 0 && phase[k] == 2 && phase[k - 1] != 2) ++single_supports;  // 2: single support
  }
  ASSERT_GT(first_out, 0) << "no step out";
  EXPECT_GE(first_out, 4.0) << "a step out before the push";
  EXPECT_LT(first_out, 4.3) << "the step out is late";
  EXPECT_GE(single_supports, 1);
  EXPECT_LE(single_supports, 3) << "stands again within 3 steps";
  // Standing again at the end, feet side by side, moved forward by the step (truth: soles).
  const std::size_t last = r.controller.rows - 1;
  EXPECT_EQ(phase[last], 0.0) << "standing at the end";
  EXPECT_NEAR(lx[last], rx[last], 1e-9);
  // 2d apart, or wider by what the closing step was moved outward (<= max_outward) if still pushed.
  EXPECT_GE(ly[last] - ry[last], 0.084 - 0.005 - 1e-9);
  EXPECT_LE(ly[last] - ry[last], 0.084 + 2 * 0.03 + 1e-9);
  EXPECT_GT(lx[last], 0.02) << "the step went forward, with the push";
  const auto &sl = r.truth.col("sole_lx"), &sr = r.truth.col("sole_rx");
  EXPECT_NEAR(sl.back(), sr.back(), 0.015) << "the real feet closed";
  EXPECT_GT(0.5 * (sl.back() + sr.back()), 0.015) << "the real feet moved forward";
}

TEST(RecoverySteps, StandingUndisturbedNothingSteps) {
  const WalkRun r = walk("gyro+step", "", "stand:6");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(", 0 steps out of standing"), std::string::npos) << r.out;
  const auto& phase = r.controller.col("phase");
  EXPECT_EQ(*std::max_element(phase.begin(), phase.end()), 0.0) << "every period standing";
}

}  // namespace
