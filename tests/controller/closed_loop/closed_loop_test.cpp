// darwin-walk walking darwin-sim's ODE DARwIn-OP through the byte-exact bus, in lockstep, exactly as
// it would walk the real robot. Every verdict comes from the simulator's ground-truth log, never from
// the controller's own belief.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <fstream>
#include <algorithm>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <tuple>

#include "log_wait.hpp"
#include "sim_process.hpp"
#include "darwin/experiment/run_table.hpp"

namespace {



using darwin::closed_loop_test::wait_for_rows;
using darwin::sim::apptest::Process;
using darwin::sim::apptest::SimProcess;
using darwin::sim::apptest::Clock;
using darwin::experiment::Table;
using darwin::experiment::progress;
using darwin::experiment::fell;
using darwin::experiment::read_csv;
using namespace std::chrono_literals;

struct WalkRun {
  int exit_code = -1;
  std::string walk_stderr, walk_stdout;
  Table truth, controller;
};

WalkRun run_walk(const std::vector<std::string>& walk_args, const std::vector<std::string>& sim_extra = {}) {
  std::vector<std::string> sim_args{"--plant", "ode", "--clock", "lockstep"};
  WalkRun run;
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto truth_path = dir / "truth.csv", ctl_path = dir / "controller.csv";
  sim_args.insert(sim_args.end(), {"--log", truth_path.string()});
  sim_args.insert(sim_args.end(), sim_extra.begin(), sim_extra.end());
  {
    SimProcess sim(sim_args, /*ideal_lockstep=*/false);
    // Lockstep: a longer reply deadline changes nothing in the simulation; it only keeps a loaded CI
    // machine from turning a late reply into a missed period.
    std::vector<std::string> args{"--port", sim.link(), "--clock", "lockstep", "--log", ctl_path.string(),
                                  "--timeout-margin-ms", "200"};
    args.insert(args.end(), walk_args.begin(), walk_args.end());
    Process walk(DARWIN_WALK_EXE, args, dir, "darwin-walk");
    run.exit_code = walk.wait(300s);
    run.walk_stderr = walk.stderr_text();
    run.walk_stdout = walk.stdout_text();
  }  // darwin-sim stops here, flushing its log
  run.truth = read_csv(truth_path);
  run.controller = read_csv(ctl_path);
  std::filesystem::remove_all(dir);
  return run;
}

// Where the true CoP and a logged point are compared.
enum class Frame {
  // The common start frame: darwin-sim's origin is midway between the soles at t = 0 with x along the
  // initial heading, darwin-walk's walk frame starts midway between the feet, x forward (the 1 mm
  // between ankle axis and sole centre is below anything measured here). Includes the drift between
  // where the robot is and where the plan thinks it is.
  Common,
  // Relative to the feet, free of that drift: in single support (one foot carries > 95 % of the load),
  // the true CoP in the actual stance sole's frame (ground truth sole_*) against the logged point in the
  // planned stance sole's frame (darwin-walk's foot_*).
  StanceFoot,
};

// RMS distance (m) between the true centre of pressure (ground truth) and a point the controller
// logged (columns x_col, y_col), over the walking periods with ground contact; `samples` gets the count.
double rms_from_true_cop(const WalkRun& run, const std::string& x_col, const std::string& y_col, Frame frame = Frame::Common,
                         long* samples = nullptr) {
  const auto &tr = run.controller.col("t_run"), &cx = run.controller.col(x_col), &cy = run.controller.col(y_col);
  const auto& phase = run.controller.col("phase");
  const auto &tt = run.truth.col("t"), &px = run.truth.col("cop_x"), &py = run.truth.col("cop_y");
  const auto &fl = run.truth.col("force_l"), &fr = run.truth.col("force_r");
  if (tr.empty() || tt.empty()) return NAN;
  using darwin::experiment::in_heading_frame;
  double sum = 0;
  long n = 0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    if (phase[k] == 0) continue;  // standing
    // The ground-truth row written after this period's BULK_READ.
    const auto at = std::lower_bound(tt.begin(), tt.end(), tr[k] + 0.01 - 1e-6) - tt.begin();
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(at), tt.size() - 1);
    const double total = fl[i] + fr[i];
    if (std::isnan(px[i]) || total < 1.0) continue;  // no CoP without ground contact
    std::pair<double, double> truth{px[i], py[i]}, logged{cx[k], cy[k]};
    if (frame == Frame::StanceFoot) {
      if (std::max(fl[i], fr[i]) < 0.95 * total) continue;
      const std::string side = fl[i] > fr[i] ? "l" : "r";
      // The stance foot's ankle-axis point (what the plan's foot_* is), from the logged sole centre.
      const double yaw = run.truth.col("sole_" + side + "yaw")[i];
      const auto ankle = darwin::experiment::ankle_point_from_sole(run.truth.col("sole_" + side + "x")[i],
                                                                   run.truth.col("sole_" + side + "y")[i], yaw, side == "l" ? 0 : 1);
      truth = in_heading_frame(px[i], py[i], ankle.first, ankle.second, yaw);
      logged = in_heading_frame(cx[k], cy[k], run.controller.col("foot_" + side + "_x")[k], run.controller.col("foot_" + side + "_y")[k],
                        run.controller.col("foot_" + side + "_yaw")[k]);
    }
    sum += std::pow(truth.first - logged.first, 2) + std::pow(truth.second - logged.second, 2);
    ++n;
  }
  if (samples) *samples = n;
  return n ? std::sqrt(sum / static_cast<double>(n)) : NAN;
}

double cop_vs_zmp_reference_rms(const WalkRun& run) { return rms_from_true_cop(run, "zmp_ref_x", "zmp_ref_y"); }

void report(const char* name, const WalkRun& run) {
  const auto p = progress(run.truth);
  const auto track = darwin::experiment::foot_relative_tracking(run.truth, run.controller);
  std::printf("[closed loop] %s: forward %.3f m, left %.3f m, heading %+.3f rad, CoP-vs-ZMP-ref RMS %.1f mm (common frame), "
              "%.1f mm relative to the feet (single support %.1f, double support %.1f), exit %d\n%s",
              name, p.forward, p.left, p.heading, 1000 * cop_vs_zmp_reference_rms(run), 1000 * track.rms_m,
              1000 * track.single_support_rms_m, 1000 * track.double_support_rms_m, run.exit_code,
              run.walk_stdout.c_str());
}

}  // namespace

TEST(ClosedLoop, WalksForwardAtTenCentimetresPerSecondForThirtySeconds) {
  const auto run = run_walk({"--walk", "0.1,0,0@30"});
  report("forward 0.1 m/s x 30 s", run);
  ASSERT_EQ(run.exit_code, 0) << run.walk_stderr;
  EXPECT_FALSE(fell(run.truth));
  const auto p = progress(run.truth);
  EXPECT_NEAR(p.forward, 3.0, 0.6);
  EXPECT_LT(std::abs(p.left), 0.6) << "drifted sideways";
  EXPECT_LT(std::abs(p.heading), 0.3) << "turned while walking straight";
  EXPECT_NE(run.walk_stdout.find(", 0 rate-limited"), std::string::npos) << "goals held back by safety.max_goal_rate";
  // Issue 9: the default (lqr, the multibody correction, the joint feedback everywhere) tracks the
  // ZMP reference to within 20 mm RMS relative to the feet (17.9 mm; 24.4 before those defaults).
  EXPECT_LT(darwin::experiment::foot_relative_tracking(run.truth, run.controller).rms_m, 0.020);
}

// ---- balance modes: forward 0.1 m/s for 10 s with each --balance ------------------------------

namespace {

// RMS of |u_s| (m/s^3) over the walking periods of the controller log; `finite` false if any is not.
double u_s_rms(const WalkRun& run, bool* finite) {
  const auto &ux = run.controller.col("u_s_x"), &uy = run.controller.col("u_s_y"), &phase = run.controller.col("phase");
  double sum = 0;
  long n = 0;
  *finite = true;
  for (std::size_t k = 0; k < ux.size(); ++k) {
    if (!std::isfinite(ux[k]) || !std::isfinite(uy[k])) *finite = false;
    if (phase[k] == 0) continue;
    sum += ux[k] * ux[k] + uy[k] * uy[k];
    ++n;
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

void walk_forward_with_balance(const std::string& mode, bool closes_loop) {
  const auto run = run_walk({"--balance", mode, "--walk", "0.1,0,0@10"});
  bool finite = true;
  const double u_rms = u_s_rms(run, &finite);
  report(("forward 0.1 m/s x 10 s, --balance " + mode).c_str(), run);
  std::printf("[closed loop] --balance %s: fell %s, u_s RMS %.3f m/s^3 over the walk\n", mode.c_str(),
              fell(run.truth) ? "yes" : "no", u_rms);
  ASSERT_EQ(run.exit_code, 0) << run.walk_stderr;
  EXPECT_FALSE(fell(run.truth));
  EXPECT_NEAR(progress(run.truth).forward, 1.0, 0.3);
  EXPECT_TRUE(finite) << "u_s not finite in the log";
  EXPECT_NE(run.walk_stdout.find(", 0 rate-limited"), std::string::npos) << "goals held back by safety.max_goal_rate";
  if (closes_loop) {
    EXPECT_GT(u_rms, 0.0) << "u_s is zero: the loop is not closed";
    // Issue 9's tracking target for the supervisor modes (fuzzy 19.4, lqr 19.5 mm over this walk).
    EXPECT_LT(darwin::experiment::foot_relative_tracking(run.truth, run.controller).rms_m, 0.020);
  } else {
    EXPECT_EQ(u_rms, 0.0) << "u_s must be zero without a supervisor";
  }
}

}  // namespace

TEST(ClosedLoop, BalancePreviewWalksForward) { walk_forward_with_balance("preview", false); }
TEST(ClosedLoop, BalanceGyroWalksForward) { walk_forward_with_balance("gyro", false); }
TEST(ClosedLoop, BalanceFuzzyWalksForward) { walk_forward_with_balance("fuzzy", true); }
TEST(ClosedLoop, BalanceLqrWalksForward) { walk_forward_with_balance("lqr", true); }

// ---- state estimate: the estimated COM against the true COM while walking ------------------------

namespace {


struct ComEstimateError {
  double common_rms_m = NAN;         // estimate vs true COM, both in the common start frame (includes slip drift)
  double foot_relative_rms_m = NAN;  // relative to the stance foot (planned for the estimate, actual for the truth)
  double single_support_rms_m = NAN, double_support_rms_m = NAN;
  double foot_relative_mean_x_m = NAN, foot_relative_mean_y_m = NAN;  // bias, stance foot frame
  long samples = 0;
};

// The state estimate logged in controller row k was made before that row's tick from the previous
// period's read, i.e. against the plan of row k - 1 and the robot as the ground-truth row at
// t_run[k - 1] + period (= t_run[k]) shows it. Relative to the feet: true COM minus the actual stance
// sole's ankle point (sole_* moved by the sole-centre offset) against estimated COM minus the planned
// stance foot (foot_*), each in its foot's heading frame, so the drift between where the robot is and
// where the plan thinks it is does not count; in single support (row k - 1's planned foot heights differ)
// the lower planned foot, in double support the mean over both feet. Walking periods only.
ComEstimateError com_estimate_error(const Table& truth, const Table& controller, double period_s = 0.01) {
  using darwin::experiment::in_heading_frame;
  ComEstimateError out;
  const auto &tr = controller.col("t_run"), &phase = controller.col("phase");
  const auto &ex = controller.col("com_est_x"), &ey = controller.col("com_est_y");
  const auto &tt = truth.col("t"), &cx = truth.col("com_x"), &cy = truth.col("com_y");
  if (tr.size() < 2 || tt.empty()) return out;
  const char* sides[2] = {"l", "r"};
  double common = 0, rel[2] = {0, 0}, mean_x = 0, mean_y = 0;
  long n_rel[2] = {0, 0};
  for (std::size_t k = 1; k < tr.size(); ++k) {
    const std::size_t plan = k - 1;
    if (phase[plan] == 0) continue;  // standing
    const auto at = std::lower_bound(tt.begin(), tt.end(), tr[plan] + period_s - 1e-6) - tt.begin();
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(at), tt.size() - 1);
    common += std::pow(ex[k] - cx[i], 2) + std::pow(ey[k] - cy[i], 2);
    const double lz = controller.col("foot_l_z")[plan], rz = controller.col("foot_r_z")[plan];
    const bool single = phase[plan] == 2 && lz != rz;
    double dx = 0, dy = 0;
    int feet = 0;
    for (int f = 0; f < 2; ++f) {
      if (single && (f == 0) != (lz < rz)) continue;  // not the stance foot
      const std::string s = sides[f];
      // The actual foot's ankle-axis point (what foot_* is) from the logged sole-box centre.
      const double yaw = truth.col("sole_" + s + "yaw")[i];
      const auto ankle = darwin::experiment::ankle_point_from_sole(truth.col("sole_" + s + "x")[i], truth.col("sole_" + s + "y")[i], yaw, f);
      const auto t = in_heading_frame(cx[i], cy[i], ankle.first, ankle.second, yaw);
      const auto e = in_heading_frame(ex[k], ey[k], controller.col("foot_" + s + "_x")[plan],
                                      controller.col("foot_" + s + "_y")[plan], controller.col("foot_" + s + "_yaw")[plan]);
      dx += e.first - t.first, dy += e.second - t.second, ++feet;
    }
    dx /= feet, dy /= feet;
    rel[single] += dx * dx + dy * dy, ++n_rel[single];
    mean_x += dx, mean_y += dy;
  }
  out.samples = n_rel[0] + n_rel[1];
  if (!out.samples) return out;
  const auto n = static_cast<double>(out.samples);
  out.common_rms_m = std::sqrt(common / n);
  out.foot_relative_rms_m = std::sqrt((rel[0] + rel[1]) / n);
  if (n_rel[1]) out.single_support_rms_m = std::sqrt(rel[1] / static_cast<double>(n_rel[1]));
  if (n_rel[0]) out.double_support_rms_m = std::sqrt(rel[0] / static_cast<double>(n_rel[0]));
  out.foot_relative_mean_x_m = mean_x / n, out.foot_relative_mean_y_m = mean_y / n;
  return out;
}

// Issue 9's acceptance: the estimated COM within 10 mm RMS of the true COM, relative to the stance
// foot, walking forward 0.1 m/s for 10 s.
void estimated_com_tracks_the_true_com(const std::vector<std::string>& balance) {
  std::vector<std::string> args = balance;
  args.insert(args.end(), {"--walk", "0.1,0,0@10"});
  const auto run = run_walk(args);
  ASSERT_EQ(run.exit_code, 0) << run.walk_stderr;
  ASSERT_FALSE(fell(run.truth));
  const auto e = com_estimate_error(run.truth, run.controller);
  std::printf("[closed loop] estimated vs true COM, forward 0.1 m/s x 10 s, balance %s: RMS %.1f mm relative to the "
              "stance foot (single support %.1f, double support %.1f; mean %+.1f mm x, %+.1f mm y), %.1f mm in the "
              "common frame, over %ld periods\n",
              balance.empty() ? "default" : balance.back().c_str(), 1000 * e.foot_relative_rms_m,
              1000 * e.single_support_rms_m, 1000 * e.double_support_rms_m, 1000 * e.foot_relative_mean_x_m,
              1000 * e.foot_relative_mean_y_m, 1000 * e.common_rms_m, e.samples);
  ASSERT_GT(e.samples, 900);
  EXPECT_LE(e.foot_relative_rms_m, 0.010);
}

}  // namespace

TEST(ClosedLoop, EstimatedComWithinTenMillimetresOfTheTrueComInTheDefaultMode) { estimated_com_tracks_the_true_com({}); }
TEST(ClosedLoop, EstimatedComWithinTenMillimetresOfTheTrueComInFuzzyMode) {
  estimated_com_tracks_the_true_com({"--balance", "fuzzy"});
}

// The measure itself, on synthetic logs: an estimate that is right relative to the feet while the
// robot has slipped 0.1 m forward and 0.2 m left of the plan has no foot-relative error (but the common
// frame sees the slip); the sole-centre offset of the ground truth is not error; a 4 mm offset is.
TEST(ComEstimateError, SlipIsNotErrorButAnOffsetIs) {
  const double slip_x = 0.1, slip_y = 0.2;
  auto make = [&](double offset_x, Table& ctl, Table& truth) {
    ctl = {}, truth = {};
    // rows: standing, single support on the left (right foot lifted), double support, double support
    const double phases[4] = {0, 2, 1, 1}, rz[4] = {0, 0.01, 0, 0};
    for (int k = 0; k < 4; ++k) {
      const double t = 2.5 + 0.01 * k, com_x = 0.01 * k, com_y = 0.02;
      ctl.columns["t_run"].push_back(t), ctl.columns["phase"].push_back(phases[k]);
      ctl.columns["com_est_x"].push_back(com_x + offset_x), ctl.columns["com_est_y"].push_back(com_y);
      for (auto [f, x, y, z] : {std::tuple{"l", 0.0, 0.037, 0.0}, std::tuple{"r", 0.04, -0.037, rz[k]}}) {
        const double outward = std::string(f) == "l" ? 0.011 : -0.011;
        ctl.columns[std::string("foot_") + f + "_x"].push_back(x), ctl.columns[std::string("foot_") + f + "_y"].push_back(y);
        ctl.columns[std::string("foot_") + f + "_z"].push_back(z), ctl.columns[std::string("foot_") + f + "_yaw"].push_back(0);
        truth.columns[std::string("sole_") + f + "x"].push_back(x + slip_x - 0.001);
        truth.columns[std::string("sole_") + f + "y"].push_back(y + slip_y + outward);
        truth.columns[std::string("sole_") + f + "yaw"].push_back(0);
      }
      // the truth of the read that row k's estimate was made from (row k - 1's period): t_run[k]
      truth.columns["t"].push_back(t);
      truth.columns["com_x"].push_back(com_x + slip_x), truth.columns["com_y"].push_back(com_y + slip_y);
    }
  };
  Table ctl, truth;
  make(0.0, ctl, truth);
  auto e = com_estimate_error(truth, ctl);
  EXPECT_EQ(e.samples, 2);  // rows 2 and 3 (their plans, rows 1 and 2, walk)
  EXPECT_NEAR(e.foot_relative_rms_m, 0.0, 1e-12);
  EXPECT_NEAR(e.common_rms_m, std::hypot(slip_x, slip_y), 1e-12);
  make(0.004, ctl, truth);
  e = com_estimate_error(truth, ctl);
  EXPECT_NEAR(e.foot_relative_rms_m, 0.004, 1e-12);
  EXPECT_NEAR(e.single_support_rms_m, 0.004, 1e-12);
  EXPECT_NEAR(e.double_support_rms_m, 0.004, 1e-12);
  EXPECT_NEAR(e.foot_relative_mean_x_m, 0.004, 1e-12);
}

TEST(ClosedLoop, WalksSidewaysAtFiveCentimetresPerSecond) {
  const auto run = run_walk({"--walk", "0,0.05,0@20"});
  report("sideways 0.05 m/s x 20 s", run);
  ASSERT_EQ(run.exit_code, 0) << run.walk_stderr;
  EXPECT_FALSE(fell(run.truth));
  const auto p = progress(run.truth);
  EXPECT_NEAR(p.left, 1.0, 0.2);
  EXPECT_LT(std::abs(p.heading), 0.3);
}

TEST(ClosedLoop, TurnsAtPointThreeRadiansPerSecond) {
  const auto run = run_walk({"--walk", "0,0,0.3@20"});
  report("turn 0.3 rad/s x 20 s", run);
  ASSERT_EQ(run.exit_code, 0) << run.walk_stderr;
  EXPECT_FALSE(fell(run.truth));
  EXPECT_NEAR(progress(run.truth).heading, 6.0, 1.2);
}

TEST(ClosedLoop, SigintFinishesTheStepAndStands) {
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto truth_path = dir / "truth.csv";
  int exit_code = -1;
  std::string out;
  {
    SimProcess sim({"--plant", "ode", "--clock", "lockstep", "--log", truth_path.string()}, false);
    Process walk(DARWIN_WALK_EXE, {"--port", sim.link(), "--clock", "lockstep", "--timeout-margin-ms", "200", "--walk", "0.1,0,0@600"}, dir,
                 "darwin-walk");
    // Let it get well into the walk (0.15 m forward in the ground truth), then interrupt.
    ASSERT_TRUE(wait_for_rows(truth_path, 300, 120s, "base_x", 0.15)) << "the walk did not get 0.15 m forward";
    ASSERT_TRUE(walk.running()) << walk.stderr_text();
    walk.signal(SIGINT);
    exit_code = walk.wait(60s);
    out = walk.stdout_text();
  }
  const Table truth = read_csv(truth_path);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(exit_code, 0) << out;
  EXPECT_NE(out.find("interrupted"), std::string::npos) << out;
  ASSERT_GT(truth.rows, 300u);
  EXPECT_FALSE(fell(truth));
  EXPECT_GT(progress(truth).forward, 0.1) << "it was walking when interrupted";
  // Standing at the end: both feet carry weight, the trunk is still.
  const auto &fl = truth.col("force_l"), &fr = truth.col("force_r"), &x = truth.col("base_x");
  EXPECT_GT(fl.back(), 5.0);
  EXPECT_GT(fr.back(), 5.0);
  EXPECT_NEAR(x.back(), x[x.size() - 20], 0.005) << "still moving after the stop";
}

TEST(ClosedLoop, VanishingRobotEndsTheRunWithOneLineAndAWholeLog) {
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto log_path = dir / "controller.csv";
  int exit_code = -1;
  std::string err;
  {
    auto sim = std::make_unique<SimProcess>(std::vector<std::string>{"--plant", "ode", "--clock", "lockstep"}, false);
    Process walk(DARWIN_WALK_EXE, {"--port", sim->link(), "--clock", "lockstep", "--walk", "0.1,0,0@600", "--log", log_path.string()},
                 dir, "darwin-walk");
    ASSERT_TRUE(wait_for_rows(log_path, 20, 120s)) << "darwin-walk wrote no log";
    ASSERT_TRUE(walk.running()) << walk.stderr_text();
    sim->process().signal(SIGKILL);  // the robot's USB cable is pulled
    const auto t0 = Clock::now();
    exit_code = walk.wait(30s);
    EXPECT_LT(Clock::now() - t0, 2s) << "a lost port must end the run at once";
    err = walk.stderr_text();
    sim.reset();
  }
  EXPECT_EQ(exit_code, 6);
  EXPECT_TRUE(std::count(err.begin(), err.end(), '\n') == 1 && err.find("lost the robot") != std::string::npos) << err;
  // Every row of the log is whole: the header's column count on every line, a newline at the end.
  std::ifstream in(log_path);
  std::string header, line, last;
  std::getline(in, header);
  const auto columns = std::count(header.begin(), header.end(), ',');
  long rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << "row " << rows;
    ++rows;
  }
  EXPECT_GT(rows, 10);
  std::filesystem::remove_all(dir);
}

TEST(ClosedLoop, FsrFeetGiveTheMeasuredZmp) {
  const auto run = run_walk({"--walk", "0.1,0,0@8"}, {"--fsr"});
  ASSERT_EQ(run.exit_code, 0) << run.walk_stderr;
  EXPECT_NE(run.walk_stdout.find("FSR estimate"), std::string::npos) << run.walk_stdout;
  // The controller's measured ZMP (FSR cells placed with the planned feet) against the simulator's
  // true centre of pressure, over the walk.
  // Compared relative to the stance foot (the FSR cells sit on the planned feet, so the drift between
  // plan and robot is not the FSRs' error); the common-frame figure is printed beside it.
  long n = 0;
  const double rms = rms_from_true_cop(run, "zmp_meas_x", "zmp_meas_y", Frame::StanceFoot, &n);
  ASSERT_GT(n, 250);
  std::printf("[closed loop] FSR measured ZMP vs true CoP: RMS %.1f mm relative to the stance foot over %ld single-support "
              "periods (%.1f mm in the common frame)\n", 1000 * rms, n, 1000 * rms_from_true_cop(run, "zmp_meas_x", "zmp_meas_y"));
  EXPECT_LT(rms, 0.002);  // 0.0 mm measured: the emulated boards see the same contact forces
}

// The foot-relative tracking measure itself, on synthetic logs: a robot that walks the plan exactly
// but 0.2 m off to the side and 0.1 m ahead (drift) tracks perfectly (the sole centre's offset from
// the ankle axis is not an error either); a CoP 5 mm behind the reference
// in the support foot's frame is a 5 mm error, in single and in double support.
TEST(FootRelativeTracking, DriftIsNotTrackingErrorButAnOffsetIs) {
  using darwin::experiment::foot_relative_tracking;
  Table ctl, truth;
  const double drift_x = 0.1, drift_y = 0.2;
  auto row = [&](double t, double phase, double lz, double rz, double ref_x, double ref_y, double cop_offset_x) {
    ctl.columns["t_run"].push_back(t), ctl.columns["phase"].push_back(phase);
    ctl.columns["zmp_ref_x"].push_back(ref_x), ctl.columns["zmp_ref_y"].push_back(ref_y);
    const double lx = 0.0, ly = 0.037, rx = 0.04, ry = -0.037;
    for (auto [f, x, y, z] : {std::tuple{"l", lx, ly, lz}, std::tuple{"r", rx, ry, rz}}) {
      ctl.columns[std::string("foot_") + f + "_x"].push_back(x), ctl.columns[std::string("foot_") + f + "_y"].push_back(y);
      ctl.columns[std::string("foot_") + f + "_z"].push_back(z), ctl.columns[std::string("foot_") + f + "_yaw"].push_back(0);
      // darwin-sim logs the sole box's centre: 1 mm back and 11 mm outward of the ankle axis.
      truth.columns[std::string("sole_") + f + "x"].push_back(x + drift_x - 0.001);
      truth.columns[std::string("sole_") + f + "y"].push_back(y + drift_y + (std::string(f) == "l" ? 0.011 : -0.011));
      truth.columns[std::string("sole_") + f + "z"].push_back(0), truth.columns[std::string("sole_") + f + "yaw"].push_back(0);
    }
    truth.columns["t"].push_back(t + 0.01);
    truth.columns["cop_x"].push_back(ref_x + drift_x + cop_offset_x), truth.columns["cop_y"].push_back(ref_y + drift_y);
    truth.columns["force_l"].push_back(lz == 0 ? 15 : 0), truth.columns["force_r"].push_back(rz == 0 ? 15 : 0);
  };
  // single support on the left (right foot lifted), then double support halfway to the right foot
  row(0.00, 2, 0.0, 0.01, 0.005, 0.030, 0.0);
  row(0.01, 1, 0.0, 0.0, 0.020, 0.0, 0.0);
  EXPECT_NEAR(foot_relative_tracking(truth, ctl).rms_m, 0.0, 1e-12);
  Table ctl2 = ctl, truth2 = truth;
  ctl = {}, truth = {};
  row(0.00, 2, 0.0, 0.01, 0.005, 0.030, -0.005);
  row(0.01, 1, 0.0, 0.0, 0.020, 0.0, -0.005);
  const auto e = foot_relative_tracking(truth, ctl);
  EXPECT_NEAR(e.rms_m, 0.005, 1e-12);
  EXPECT_NEAR(e.single_support_rms_m, 0.005, 1e-12);
  EXPECT_NEAR(e.double_support_rms_m, 0.005, 1e-12);
  EXPECT_EQ(e.samples, 2);
  EXPECT_EQ(e.single_support_samples, 1);
  // the common-frame comparison of the same drifted run would see the drift (0.22 m)
  EXPECT_GT(std::hypot(truth2.col("cop_x")[0] - ctl2.col("zmp_ref_x")[0], truth2.col("cop_y")[0] - ctl2.col("zmp_ref_y")[0]), 0.2);
}

// ---- bad input: one clear line, non-zero exit, and not a single motion command on the bus --------

namespace {

struct Refusal {
  int exit_code = -1;
  std::string stderr_text, sim_log;
};

// Runs darwin-walk with `args` against a verbose ideal-plant darwin-sim (optionally with sim flags).
Refusal refuse(const std::vector<std::string>& args, const std::vector<std::string>& sim_extra = {}, bool with_port = true) {
  std::vector<std::string> sim_args{"--plant", "ideal", "--clock", "lockstep", "-v"};
  sim_args.insert(sim_args.end(), sim_extra.begin(), sim_extra.end());
  SimProcess sim(sim_args, false);
  std::vector<std::string> all;
  if (with_port) all = {"--port", sim.link(), "--clock", "lockstep"};
  all.insert(all.end(), args.begin(), args.end());
  Process walk(DARWIN_WALK_EXE, all, sim.dir(), "darwin-walk");
  Refusal r;
  r.exit_code = walk.wait(60s);
  r.stderr_text = walk.stderr_text();
  std::this_thread::sleep_for(100ms);
  r.sim_log = sim.process().stderr_text();
  return r;
}

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

// Motion commands: any SYNC_WRITE, or any WRITE to a servo or to broadcast.
bool sent_motion(const std::string& sim_log) {
  std::istringstream in(sim_log);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("rx ", 0) != 0) continue;
    if (line.find("SYNC_WRITE") != std::string::npos || line.find("REG_WRITE") != std::string::npos) return true;
    const auto w = line.find("WRITE id ");
    if (w != std::string::npos && std::stoi(line.substr(w + 9)) != 200) return true;
  }
  return false;
}

std::string write_file(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST(DarwinWalkRefuses, NegativeComHeight) {
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto r = refuse({"--config", write_file(dir, "bad.yaml", "com_height: -0.2\n"), "--walk", "0.1,0,0@2"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("com_height"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log));
  std::filesystem::remove_all(dir);
}

TEST(DarwinWalkRefuses, MissingConfigFile) {
  const auto r = refuse({"--config", "/nonexistent/walk.yaml"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log));
}

TEST(DarwinWalkRefuses, UnreachableStepLength) {
  const auto dir = darwin::sim::apptest::make_temp_dir();
  auto r = refuse({"--config", write_file(dir, "far.yaml", "step: {max_forward: 0.3}\n")});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log));
  // A command needing longer steps than configured is refused too.
  r = refuse({"--walk", "2.0,0,0@5"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("max_forward"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log));
  std::filesystem::remove_all(dir);
}

TEST(DarwinWalkRefuses, PortThatDoesNotExist) {
  const auto r = refuse({"--port", "/dev/does-not-exist", "--walk", "0.1,0,0@2"}, {}, /*with_port=*/false);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("/dev/does-not-exist"), std::string::npos);
}

TEST(DarwinWalkRefuses, BusWithAMissingServo) {
  const auto r = refuse({"--walk", "0.1,0,0@2"}, {"--silent", "7"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("7 (R_HIP_YAW)"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log)) << r.sim_log;
}

TEST(DarwinWalkRefuses, SentMotionDetectorCanSeeMotion) {
  // The refusal tests are only meaningful if a normal start is visible in the same log.
  const auto r = refuse({"--walk", "0,0,0@0.2"});
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_TRUE(sent_motion(r.sim_log));
}

// ---- start-up checks (issue 11 item 2): before anything moves ------------------------------------

TEST(DarwinWalkRefuses, ServoReportingAnAlarm) {
  // Servo 9's status packets carry the overload bit from the start (darwin-sim fault injection).
  const auto r = refuse({"--walk", "0.1,0,0@2"}, {"--servo-error", "9:overload@0"});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("servo 9 (R_HIP_ROLL) reports overload"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log)) << r.sim_log;
}

TEST(DarwinWalkRefuses, SupplyVoltageBelowTheLimit) {
  // darwin-sim supplies 12.0 V; a limit above it must stop the walk before it starts.
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto r = refuse({"--config", write_file(dir, "v.yaml", "startup: {min_voltage_v: 12.5}\n"), "--walk", "0.1,0,0@2"});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("supply voltage 12.0 V is below 12.5 V"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log)) << r.sim_log;
  // The head LED was turned red (0x001F: WRITE word 200/26 = 1F 00) after the orange of "checking".
  EXPECT_NE(r.sim_log.find("FF FF C8 05 03 1A 1F 00"), std::string::npos) << r.sim_log;
  std::filesystem::remove_all(dir);
}

TEST(DarwinWalkRefuses, ServoFirmwareOrModelOtherThanConfigured) {
  // darwin-sim's MX-28s are model 29 with firmware 0x1E (30).
  const auto dir = darwin::sim::apptest::make_temp_dir();
  auto r = refuse({"--config", write_file(dir, "fw.yaml", "startup: {min_servo_firmware: 31}\n"), "--walk", "0.1,0,0@2"});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("servo 1 (R_SHOULDER_PITCH) has firmware 30, below 31"), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("servo 20 "), std::string::npos) << "every servo is named: " << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log)) << r.sim_log;
  r = refuse({"--config", write_file(dir, "model.yaml", "startup: {servo_model: 310}\n"), "--walk", "0.1,0,0@2"});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.stderr_text.find("is model 29 (MX-28), expected 310"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log)) << r.sim_log;
  std::filesystem::remove_all(dir);
}

TEST(DarwinWalkRefuses, ButtonsWithoutAWalkToStart) {
  const auto r = refuse({"--buttons"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(one_line(r.stderr_text)) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("--buttons needs --walk"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(sent_motion(r.sim_log)) << r.sim_log;
}
