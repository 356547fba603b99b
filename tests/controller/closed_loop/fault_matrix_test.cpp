// The fault matrix (issue 12): darwin-walk walking darwin-sim's ODE robot in lockstep under each
// fault darwin-sim can inject, each case judged from the ground truth (fall, distance, standing at the
// end), darwin-walk's exit code and stderr line, and its log (how soon the walk stopped after the
// fault was seen). The policy under test is controller/app/fault_policy.hpp (README "Fault policy").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "darwin/experiment/run_table.hpp"
#include "log_wait.hpp"
#include "sim_process.hpp"

namespace {

using darwin::experiment::fell;
using darwin::experiment::progress;
using darwin::experiment::read_csv;
using darwin::experiment::Table;
using darwin::sim::apptest::Clock;
using darwin::sim::apptest::Process;
using darwin::sim::apptest::SimProcess;
using namespace std::chrono_literals;

struct FaultRun {
  int exit_code = -1;
  std::string out, err, sim_err;
  Table truth, controller;
  double exit_after_s = NAN;  // wall time from the mid-run action to darwin-walk's exit
};

// darwin-walk --walk 0.1,0,0@SECONDS against darwin-sim with `sim_extra`; `action` (may be empty) runs
// with the two processes once darwin-walk has logged `rows_before` periods of the walk (read from its
// log: a fixed sleep measured the machine's load, and under it the action came during start-up).
FaultRun run_with_fault(double seconds, const std::vector<std::string>& sim_extra,
                        std::function<void(SimProcess&, Process&)> action = {}, std::size_t rows_before = 0) {
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto truth_path = dir / "truth.csv", ctl_path = dir / "controller.csv";
  std::vector<std::string> sim_args{"--plant", "ode", "--clock", "lockstep", "--log", truth_path.string()};
  sim_args.insert(sim_args.end(), sim_extra.begin(), sim_extra.end());
  FaultRun run;
  {
    SimProcess sim(sim_args, false);
    // The default reply deadline (5 ms margin): a lost reply must cost what it costs on the robot.
    Process walk(DARWIN_WALK_EXE,
                 {"--port", sim.link(), "--clock", "lockstep", "--walk", "0.1,0,0@" + std::to_string(seconds), "--log",
                  ctl_path.string()},
                 dir, "darwin-walk");
    if (action) {
      EXPECT_TRUE(darwin::closed_loop_test::wait_for_rows(ctl_path, rows_before, 120s)) << "the walk did not get going";
      EXPECT_TRUE(walk.running()) << walk.stderr_text();
      const auto t0 = Clock::now();
      action(sim, walk);
      run.exit_code = walk.wait(120s);
      run.exit_after_s = std::chrono::duration<double>(Clock::now() - t0).count();
    } else {
      run.exit_code = walk.wait(300s);
    }
    run.out = walk.stdout_text();
    run.err = walk.stderr_text();
    if (sim.process().running()) {
      sim.process().signal(SIGTERM);
      sim.process().wait(10s);
    }
    run.sim_err = sim.process().stderr_text();
  }
  run.truth = read_csv(truth_path);
  run.controller = read_csv(ctl_path);
  std::filesystem::remove_all(dir);
  return run;
}

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

// darwin-sim's count of GOAL_POSITION writes outside the servos' CW/CCW limits (its exit summary);
// -1 if the line is missing.
long goals_outside_limits(const std::string& sim_err) {
  const std::string key = "goals outside the servos' CW/CCW limits: ";
  const auto at = sim_err.find(key);
  return at == std::string::npos ? -1 : std::stol(sim_err.substr(at + key.size()));
}

// Standing at the end of the ground truth: both feet loaded, the trunk still over the last 0.2 s.
bool standing_at_end(const Table& truth) {
  if (truth.rows < 30) return false;
  const auto &fl = truth.col("force_l"), &fr = truth.col("force_r"), &x = truth.col("base_x"), &y = truth.col("base_y");
  const std::size_t n = truth.rows;
  return fl[n - 1] > 5.0 && fr[n - 1] > 5.0 && std::abs(x[n - 1] - x[n - 20]) < 0.005 && std::abs(y[n - 1] - y[n - 20]) < 0.005;
}

// Controller time (t_run) of the first row at or after `t_run` whose command is zero: the walk stopped.
double stop_commanded_at(const Table& ctl, double after) {
  const auto &t = ctl.col("t_run"), &vx = ctl.col("cmd_vx");
  for (std::size_t k = 0; k < ctl.rows; ++k)
    if (t[k] >= after && vx[k] == 0.0) return t[k];
  return NAN;
}

void print(const char* name, const FaultRun& r) {
  const auto p = progress(r.truth);
  std::printf("[fault matrix] %s: exit %d, forward %.2f m, fell %s, standing at end %s\n  %s  %s", name, r.exit_code, p.forward,
              fell(r.truth) ? "yes" : "no", standing_at_end(r.truth) ? "yes" : "no", r.out.c_str(), r.err.c_str());
}

// ---- faults it walks through: 60 s forward at 0.1 m/s, no fall --------------------------------

struct Walkable {
  const char* name;
  std::vector<std::string> sim;
};

class WalksThrough : public ::testing::TestWithParam<Walkable> {};

TEST_P(WalksThrough, SixtySecondsForwardWithoutFalling) {
  const auto r = run_with_fault(60, GetParam().sim);
  print(GetParam().name, r);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fell(r.truth));
  EXPECT_GT(progress(r.truth).forward, 3.0);
  EXPECT_TRUE(standing_at_end(r.truth));
  // The faults were there: the summary counts periods with a device missing.
  EXPECT_EQ(r.out.find(" 0 periods with a device missing"), std::string::npos) << r.out;
  EXPECT_EQ(goals_outside_limits(r.sim_err), 0) << r.sim_err;
}

INSTANTIATE_TEST_SUITE_P(FaultMatrix, WalksThrough,
                         ::testing::Values(Walkable{"ber_1e_4", {"--ber", "1e-4"}}, Walkable{"ber_1e_3", {"--ber", "1e-3"}},
                                           Walkable{"lost_1pc", {"--drop", "0.01"}}, Walkable{"lost_5pc", {"--drop", "0.05"}},
                                           Walkable{"lost_20pc", {"--drop", "0.2"}}),
                         [](const auto& info) { return std::string(info.param.name); });

// ---- fatal faults: the documented safe state, one line, the documented exit code -----------------

TEST(FaultMatrix, ServoOverloadOnAKneeMidWalkStopsTheWalkAndStandsWithExitFour) {
  // Sim time 5 s = controller t_run 5 s (t_run counts from the first bus period, as the sim's clock).
  const auto r = run_with_fault(20, {"--servo-error", "13:overload@5+0.5"});
  print("knee overload", r);
  EXPECT_EQ(goals_outside_limits(r.sim_err), 0) << r.sim_err;
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("servo 13 (R_KNEE) reports overload"), std::string::npos) << r.err;
  EXPECT_FALSE(fell(r.truth));
  EXPECT_TRUE(standing_at_end(r.truth));
  // Seen in the third reply with the bit (5.00 + 3 periods); the walk command is zero from the next tick.
  EXPECT_LE(stop_commanded_at(r.controller, 5.0) - 5.0, 0.05 + 1e-9);
}

TEST(FaultMatrix, DxlPowerCutMidWalkStopsCommandingAtOnceWithExitFour) {
  const auto r = run_with_fault(20, {"--power-cut", "6"});
  print("power cut", r);
  EXPECT_EQ(goals_outside_limits(r.sim_err), 0) << r.sim_err;
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("DXL power lost"), std::string::npos) << r.err;
  // The last period the controller commanded is within 100 ms of the cut.
  ASSERT_GT(r.controller.rows, 100u);
  EXPECT_LT(r.controller.col("t_run").back(), 6.0 + 0.1);
}

TEST(FaultMatrix, RepliesLaterThanTheTimeoutStopTheWalkAndStandWithExitSix) {
  // darwin-sim stops answering for 1.5 s of wall time (SIGSTOP: a hung CM730). The goals sent
  // meanwhile wait in the pty and reach the servos when it resumes, as late replies would.
  const auto r = run_with_fault(
      600, {},
      [](SimProcess& sim, Process&) {
        sim.process().signal(SIGSTOP);
        std::this_thread::sleep_for(1500ms);
        sim.process().signal(SIGCONT);
      },
      100);  // 1 s into the walk
  print("late replies", r);
  EXPECT_EQ(goals_outside_limits(r.sim_err), 0) << r.sim_err;
  EXPECT_EQ(r.exit_code, 6);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("bus failing: 10 periods in a row without any reply"), std::string::npos) << r.err;
  EXPECT_FALSE(fell(r.truth));
  EXPECT_TRUE(standing_at_end(r.truth));
  // The walk command went to zero in the period after the 10th silent one (rows keep being logged).
  const auto &answered = r.controller.col("joints_valid"), &t = r.controller.col("t_run");
  int silent = 0;
  double detected = NAN;
  for (std::size_t k = 0; k < r.controller.rows && std::isnan(detected); ++k) {
    silent = answered[k] == 0 ? silent + 1 : 0;
    if (silent == 10) detected = t[k];
  }
  ASSERT_FALSE(std::isnan(detected));
  EXPECT_LE(stop_commanded_at(r.controller, detected) - detected, 0.1);
}

TEST(FaultMatrix, SimulatorKilledMidWalkEndsTheRunAtOnceWithExitSix) {
  const auto r = run_with_fault(600, {}, [](SimProcess& sim, Process&) { sim.process().signal(SIGKILL); }, 100);
  print("simulator killed", r);
  EXPECT_EQ(r.exit_code, 6);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("lost the robot"), std::string::npos) << r.err;
  EXPECT_LT(r.exit_after_s, 0.5) << "seen at the next read, then nothing more to do";
}

TEST(FaultMatrix, TheSimulatorCountsAGoalOutsideTheLimits) {
  // The check above can fail: one WRITE of GOAL_POSITION 0 to servo 13 (R_KNEE; the ODE robot's
  // servos have the DARwIn-OP's CW/CCW limits, well inside 0..4095).
  SimProcess sim({"--plant", "ode", "--clock", "lockstep"}, false);
  {
    darwin::sim::apptest::RawPort port(sim.link());
    port.write_hex("FF FF C8 04 03 18 01 17");     // DXL power on
    std::this_thread::sleep_for(100ms);
    port.write_hex("FF FF 0D 05 03 1E 00 00 CC");  // ID 13 WRITE 30 = 0x0000
    std::this_thread::sleep_for(200ms);
  }
  sim.process().signal(SIGTERM);
  sim.process().wait(10s);
  EXPECT_EQ(goals_outside_limits(sim.process().stderr_text()), 1) << sim.process().stderr_text();
}

TEST(FaultMatrix, PtyHangUpEndsTheRunWithExitSixAndAReopenedPortWalksAgain) {
  // darwin-walk talks to a `dxl tap` pty in front of darwin-sim. Killing the tap hangs the pty up
  // (the USB cable pulled); a new tap on the same path is the cable plugged back in.
  const auto dir = darwin::sim::apptest::make_temp_dir();
  const auto tap_path = (dir / "tap").string();
  SimProcess sim({"--plant", "ode", "--clock", "lockstep"}, false);
  auto start_tap = [&](const std::string& out) {
    auto tap = std::make_unique<Process>(DXL_EXE, std::vector<std::string>{"--port", sim.link(), "tap", "--pty", tap_path, "--out",
                                                                         (dir / out).string()},
                                         dir, out);
    const auto end = Clock::now() + 10s;
    std::error_code ec;
    while (!std::filesystem::is_symlink(tap_path, ec) && Clock::now() < end) std::this_thread::sleep_for(5ms);
    return tap;
  };
  int exit_code = -1;
  double exit_after = NAN;
  std::string err;
  {
    auto tap = start_tap("first.tap");
    Process walk(DARWIN_WALK_EXE, {"--port", tap_path, "--clock", "lockstep", "--walk", "0.1,0,0@600", "--log", (dir / "walk1.csv").string()},
                 dir, "walk1");
    ASSERT_TRUE(darwin::closed_loop_test::wait_for_rows(dir / "walk1.csv", 100, 120s)) << "the walk did not get going";
    ASSERT_TRUE(walk.running()) << walk.stderr_text();
    const auto t0 = Clock::now();
    tap->signal(SIGKILL);
    exit_code = walk.wait(30s);
    exit_after = std::chrono::duration<double>(Clock::now() - t0).count();
    err = walk.stderr_text();
    tap->wait(5s);
  }
  EXPECT_EQ(exit_code, 6);
  EXPECT_TRUE(one_line(err)) << err;
  EXPECT_NE(err.find("lost the robot"), std::string::npos) << err;
  EXPECT_LT(exit_after, 0.5);
  // Reopened: the same path, a new darwin-walk, the same simulator.
  std::filesystem::remove(tap_path);
  auto tap = start_tap("second.tap");
  Process again(DARWIN_WALK_EXE, {"--port", tap_path, "--clock", "lockstep", "--walk", "0.1,0,0@2"}, dir, "walk2");
  EXPECT_EQ(again.wait(120s), 0) << again.stderr_text();
  tap->signal(SIGTERM);
  tap->wait(5s);
  std::filesystem::remove_all(dir);
}

}  // namespace
