// Landing on time (issue 9 item 6): walking forward at 0.1 m/s, darwin-walk against darwin-sim's ODE
// robot, every swing foot touches the ground within 20 ms of the end of the plan's single support, and
// level. Judged from the ground truth (force_l / force_r, sole_*pitch) against the controller log's
// phases, by darwin::experiment::touchdown_timing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "darwin/experiment/pair_run.hpp"
#include "darwin/experiment/run_table.hpp"

namespace {

using darwin::experiment::PairRunResult;
using darwin::experiment::PairRunSpec;
using darwin::experiment::TouchdownTiming;

constexpr double kDeg = 180 / std::numbers::pi;

// One forward walk of `seconds` in balance `mode`; `config_yaml` (if any) is passed with --config.
PairRunResult walk_forward(const std::string& name, double seconds, const std::string& mode, const std::string& config_yaml = {}) {
  PairRunSpec spec;
  spec.sim_exe = DARWIN_SIM_EXE;
  spec.walk_exe = DARWIN_WALK_EXE;
  spec.dir = std::filesystem::temp_directory_path() / ("darwin-landing-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(spec.dir);
  std::filesystem::create_directories(spec.dir);
  if (!config_yaml.empty()) {
    std::ofstream(spec.dir / "walk.yaml") << config_yaml;
    spec.walk_args = {"--config", (spec.dir / "walk.yaml").string()};
  }
  // Lockstep: the wide reply deadline only keeps a loaded machine from turning a late reply into a
  // retried (and so extra) simulation period.
  spec.walk_args.insert(spec.walk_args.end(), {"--timeout-margin-ms", "200", "--balance", mode, "--walk", "0.1,0,0@" + std::to_string(seconds)});
  PairRunResult r = darwin::experiment::run_pair(spec);
  std::filesystem::remove_all(spec.dir);
  return r;
}

void report(const char* what, const TouchdownTiming& t) {
  std::printf("[landing] %s: %ld steps (%ld without contact), touch-down - plan median %+.0f ms (min %+.0f, max %+.0f), "
              "swing sole pitch at contact median %+.2f deg (min %+.2f, max %+.2f)\n",
              what, t.count(), t.missed, 1000 * t.median_dt_s, 1000 * t.min_dt_s, 1000 * t.max_dt_s,
              kDeg * t.median_pitch_rad, kDeg * t.min_pitch_rad, kDeg * t.max_pitch_rad);
}

}  // namespace

// The default configuration, in every balance mode (lqr is the default).
class LandingOnTime : public ::testing::TestWithParam<std::string> {};

TEST_P(LandingOnTime, SwingFeetLandWithinTwentyMillisecondsOfThePlanWalkingForward) {
  const std::string mode = GetParam();
  const auto run = walk_forward(mode, 10, mode);
  ASSERT_TRUE(run.completed) << run.error;
  ASSERT_EQ(run.walk_exit, 0) << run.walk_stderr;
  const TouchdownTiming t = darwin::experiment::touchdown_timing(run.truth, run.controller);
  report(("default configuration, --balance " + mode).c_str(), t);
  // 10 s at 0.5 s per step.
  ASSERT_GE(t.count(), 18);
  EXPECT_EQ(t.missed, 0);
  EXPECT_LE(std::abs(t.median_dt_s), 0.020 + 1e-9);
  EXPECT_GE(t.min_dt_s, -0.020 - 1e-9) << "a swing foot landed more than 20 ms early";
  EXPECT_LE(t.max_dt_s, 0.020 + 1e-9) << "a swing foot landed more than 20 ms late";
  // Level: heel-first landings were the cause (-3.6 deg, toe up).
  EXPECT_LT(std::abs(t.median_pitch_rad) * kDeg, 1.0);
  EXPECT_GT(t.min_pitch_rad * kDeg, -2.0);
}

INSTANTIATE_TEST_SUITE_P(ClosedLoop, LandingOnTime, ::testing::Values("gyro", "preview", "fuzzy", "lqr"),
                         [](const auto& info) { return info.param; });

TEST(ClosedLoop, WithoutTheLandingCorrectionsTheSwingFeetLandEarlyOnTheirHeels) {
  // The same walk with the swing foot descending to rest, no velocity lead and no swing feedback: the
  // measurement above would fail it, on timing and on pitch (it landed 40-60 ms early, the sole pitched
  // -1.7 deg with the multibody correction, -3.6 without).
  const auto run = walk_forward("uncorrected", 6, "gyro",
                                "step: {landing_speed: 0.0}\ncompliance: {velocity_gain: 0.0}\n"
                                "swing_feedback: {placement: 0.0, leveling: 0.0}\n");
  ASSERT_TRUE(run.completed) << run.error;
  ASSERT_EQ(run.walk_exit, 0) << run.walk_stderr;
  const TouchdownTiming t = darwin::experiment::touchdown_timing(run.truth, run.controller);
  report("without the landing corrections", t);
  ASSERT_GE(t.count(), 9);
  EXPECT_LT(t.median_dt_s, -0.030);
  EXPECT_LT(t.median_pitch_rad * kDeg, -1.0 - 0.5);  // heel first, well past the on-time test's 1 deg
}
