// WalkLoop against a fake robot behind io::Robot: ideal servos (every goal reached at once), an upright
// still IMU, and a script that can fail the bus, tilt the trunk or request a stop at a given exchange.
// What is checked is the loop's policy: the schedule is walked and the robot stands at its end; a stop
// request finishes the step and stands; a lost link ends the run at once with exit code 6 and the
// reason; bus errors stop it (finish the step, stand, exit 6) only after safety.max_consecutive_bus_failures
// periods in a row; a servo alarm and a DXL power loss follow the fault policy; a fall
// releases the torque.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "walk_loop.hpp"

namespace {

using namespace darwin::controller;
using namespace darwin::controller::app;
using Pose = std::array<double, io::kJoints>;

class FakeRobot final : public io::Robot {
 public:
  // Called before each exchange is answered with its 0-based number; returns the exchange's result
  // and may change the state it answers with.
  std::function<io::HwResult(int exchange, io::RobotState& state)> script;
  std::vector<Pose> sent;  // every pose sent, in order
  int releases = 0;

  FakeRobot() {
    // Arms and legs somewhere other than the standing pose, so the start-up glide has work to do.
    for (int i = 0; i < io::kJoints; ++i) initial_[i] = 0.1 * ((i % 3) - 1);
  }
  const Pose& initial_position_rad() const override { return initial_; }
  io::HwResult exchange(const io::JointTargets& targets, io::RobotState& state, int* clamped,
                        const std::function<void()>& while_waiting) override {
    const int n = static_cast<int>(sent.size());
    sent.push_back(targets.position_rad);
    if (clamped) *clamped = 0;
    if (while_waiting) while_waiting();
    state.position_rad = targets.position_rad;
    state.joint_valid.fill(true);
    state.imu_valid = true;
    state.specific_force_mps2 = {0, 0, 9.81};
    state.angular_rate_rad_s = {0, 0, 0};
    state.devices_answered = state.devices_expected = 21;
    state.cm730_valid = true;
    state.servo_error.fill(0);
    gains.push_back(targets.p_gain);
    ++stats_.transactions;
    return script ? script(n, state) : io::HwResult{};
  }
  io::HwResult release() override {
    ++releases;
    return {};
  }
  io::HwResult set_indicators(const io::Indicators& leds) override {
    indicators.push_back(leds);
    return {};
  }
  std::vector<io::Indicators> indicators;  // every LED write, in order
  io::HwResult set_torque_limit(int index, double fraction) override {
    torque_limits.push_back({index, fraction});
    return {};
  }
  std::vector<std::pair<int, double>> torque_limits;  // every TORQUE_LIMIT write
  std::vector<std::array<std::uint8_t, io::kJoints>> gains;  // P gains of every exchange
  darwin::hil::BusStats bus_stats() const override { return stats_; }

 private:
  Pose initial_{};
  darwin::hil::BusStats stats_;
};

struct Fixture {
  WalkConfig config;
  std::unique_ptr<WalkLoop> loop;
  FakeRobot robot;
  std::atomic<bool> stop{false};
  int startup_ticks = 0;  // exchanges before the first walking tick

  Fixture() {
    // The loop's mechanics, in gyro mode: the fake is no physical robot (its IMU feels nothing, its
    // servos reach every goal at once), and the supervisor modes' u_s on its estimate leaves the plan
    // off the start-up pose for a while after a stop. Tests of the modes set their own.
    config.balance_mode = BalanceMode::Gyro;
    recreate();
    const double T = config.generator.preview.model.period;
    startup_ticks = static_cast<int>(std::ceil(config.startup_move_time / T) + std::ceil(config.startup_settle_time / T));
  }
  // A new loop from `config` (tests change it first); false, with the error reported, if it is refused.
  bool recreate() {
    std::string error;
    loop = WalkLoop::create(config, error);
    EXPECT_TRUE(loop) << error;
    return loop != nullptr;
  }
  WalkResult walk(const std::vector<WalkSegment>& schedule, bool buttons = false) {
    WalkLoopOptions options;
    options.clock = ClockMode::Lockstep;
    options.stop = &stop;
    options.buttons = buttons;
    return loop->run(robot, schedule, options);
  }
  // The standing pose: what the start-up settles on.
  const Pose& standing() const { return robot.sent.at(startup_ticks - 1); }
};

WalkSegment forward(double vx, double seconds) { return {WalkCommand{vx, 0, 0, true}, seconds}; }

double max_leg_difference(const Pose& a, const Pose& b) {
  double d = 0;
  for (int i = 6; i < 18; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// Leg joints within this of the standing pose: standing (mid-step they are 0.2 to 0.4 rad away; the
// COM is still settling, ~1 mrad, when the loop has come to a stand).
constexpr double kStandingTolerance = 5e-3;

// The exchanges, from `from` on, whose legs are away from the standing pose (stepping, shifting weight).
int moving_periods(const Fixture& f, int from, double tol = 0.05) {
  int n = 0;
  for (std::size_t k = static_cast<std::size_t>(from); k < f.robot.sent.size(); ++k)
    n += max_leg_difference(f.robot.sent[k], f.standing()) > tol;
  return n;
}

}  // namespace

TEST(WalkLoop, WalksTheScheduleThenStands) {
  Fixture f;
  const auto r = f.walk({forward(0.1, 3.0)});
  EXPECT_EQ(r.exit_code, kExitOk);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.reason, "schedule done");
  EXPECT_GE(r.stats.walked_s, 3.0);
  EXPECT_LT(r.stats.walked_s, 3.0 + f.config.stop_timeout);
  EXPECT_GE(r.stats.steps, 4);
  EXPECT_EQ(r.stats.bus.transactions, f.robot.sent.size());
  EXPECT_EQ(f.robot.releases, 0) << "a robot that stands keeps its torque";
  // It walked (legs away from the standing pose) and ended in the standing pose.
  EXPECT_GT(moving_periods(f, f.startup_ticks), 100);
  EXPECT_LT(max_leg_difference(f.robot.sent.back(), f.standing()), kStandingTolerance);
}

TEST(WalkLoop, StopRequestFinishesTheStepAndStands) {
  Fixture f;
  const int stop_at = f.startup_ticks + 200;  // 2 s into a walk scheduled for 10 minutes
  f.robot.script = [&](int n, io::RobotState&) {
    if (n == stop_at) f.stop = true;
    return io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 600)});
  EXPECT_EQ(r.exit_code, kExitOk);
  EXPECT_EQ(r.reason, "interrupted");
  EXPECT_EQ(f.robot.releases, 0);
  const int after_stop = static_cast<int>(f.robot.sent.size()) - stop_at - 1;
  // It did not freeze mid-step (it kept stepping after the request), it was not cut off by the stop
  // timeout, and it ended standing.
  EXPECT_GT(moving_periods(f, stop_at + 1), 10);
  EXPECT_LT(after_stop * f.config.generator.preview.model.period, f.config.stop_timeout);
  EXPECT_LT(max_leg_difference(f.robot.sent.back(), f.standing()), kStandingTolerance);
}

TEST(WalkLoop, LostLinkEndsTheRunAtOnceWithExitCodeSixAndTheReason) {
  Fixture f;
  const int lost_at = f.startup_ticks + 50;
  f.robot.script = [&](int n, io::RobotState&) {
    return n >= lost_at ? io::HwResult{io::HwStatus::LinkLost, "read /dev/pts/9: Input/output error"} : io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 600)});
  EXPECT_EQ(r.exit_code, kExitBus);
  EXPECT_FALSE(r.completed);
  EXPECT_EQ(r.reason, "lost the robot: read /dev/pts/9: Input/output error");
  EXPECT_EQ(f.robot.sent.size(), static_cast<std::size_t>(lost_at + 1)) << "nothing is sent after the link is gone";
  EXPECT_EQ(f.robot.releases, 0);
}

TEST(WalkLoop, LostLinkDuringStartUpSaysSo) {
  Fixture f;
  f.robot.script = [](int n, io::RobotState&) {
    return n == 10 ? io::HwResult{io::HwStatus::LinkLost, "port closed"} : io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 5)});
  EXPECT_EQ(r.exit_code, kExitBus);
  EXPECT_EQ(r.reason, "lost the robot during start-up: port closed");
  EXPECT_EQ(f.robot.sent.size(), 11u);
}

TEST(WalkLoop, BusErrorsStopTheWalkOnlyWhenTheyLastMaxConsecutivePeriods) {
  const auto failing = [](int from, int periods) {
    return [=](int n, io::RobotState& s) {
      if (n < from || n >= from + periods) return io::HwResult{};
      s.devices_answered = 0, s.cm730_valid = false, s.imu_valid = false, s.joint_valid.fill(false);
      return io::HwResult{io::HwStatus::BusError, "servo 12 did not answer"};
    };
  };
  {
    Fixture f;
    const int n = f.config.faults.bus_failures;
    f.robot.script = failing(f.startup_ticks + 100, n - 1);
    const auto r = f.walk({forward(0.1, 3)});
    EXPECT_EQ(r.exit_code, kExitOk) << r.reason;
    EXPECT_EQ(r.stats.faults.failed_periods, n - 1);
  }
  {
    // The bus stops answering for good: the walk stops (no new step), the step is finished open loop
    // from the plan (the goals still reach the servos), the robot stands, then the run ends with 6.
    Fixture f;
    const int n = f.config.faults.bus_failures, from = f.startup_ticks + 100;
    f.robot.script = failing(from, 100000);
    const auto r = f.walk({forward(0.1, 600)});
    EXPECT_EQ(r.exit_code, kExitBus);
    EXPECT_TRUE(r.completed);
    EXPECT_EQ(r.reason, "bus failing: " + std::to_string(n) + " periods in a row without any reply (servo 12 did not answer)");
    EXPECT_GT(f.robot.sent.size(), static_cast<std::size_t>(from + n)) << "it goes on commanding to stand";
    EXPECT_LT((f.robot.sent.size() - from) * f.config.generator.preview.model.period, f.config.stop_timeout);
    EXPECT_LT(max_leg_difference(f.robot.sent.back(), f.standing()), kStandingTolerance);
    EXPECT_EQ(f.robot.releases, 0);
  }
}

TEST(WalkLoop, ServoAlarmGivesTheTorqueBackAtLowerGainAndStandsWithExitFour) {
  Fixture f;
  const int at = f.startup_ticks + 150, knee = 12;  // ID 13, R_KNEE
  f.robot.script = [&](int n, io::RobotState& s) {
    if (n >= at && n < at + 50) s.servo_error[knee] = 0x20;  // overload
    return io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 600)});
  EXPECT_EQ(r.exit_code, kExitRobot);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.reason.rfind("servo 13 (R_KNEE) reports overload: torque limit restored to 50 %", 0), 0u) << r.reason;
  ASSERT_EQ(f.robot.torque_limits.size(), 1u) << "once, not every period the bit is set";
  EXPECT_EQ(f.robot.torque_limits[0].first, knee);
  EXPECT_DOUBLE_EQ(f.robot.torque_limits[0].second, 0.5);
  EXPECT_EQ(f.robot.gains[at][knee] * 1, f.robot.gains.back()[knee] * 2) << "P gain halved after the alarm";
  EXPECT_EQ(f.robot.gains[at][knee + 1], f.robot.gains.back()[knee + 1]) << "the other knee keeps its gain";
  EXPECT_LT(max_leg_difference(f.robot.sent.back(), f.standing()), kStandingTolerance);
  EXPECT_LT((f.robot.sent.size() - at) * f.config.generator.preview.model.period, f.config.stop_timeout);
}

TEST(WalkLoop, DxlPowerLossStopsCommandingAtOnceWithExitFour) {
  Fixture f;
  const int at = f.startup_ticks + 120;
  f.robot.script = [&](int n, io::RobotState& s) {
    if (n >= at) s.dxl_power = false;
    return io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 600)});
  EXPECT_EQ(r.exit_code, kExitRobot);
  EXPECT_FALSE(r.completed);
  EXPECT_EQ(r.reason, "DXL power lost (CM730 DXL_POWER reads 0): stopped commanding");
  EXPECT_EQ(f.robot.sent.size(), static_cast<std::size_t>(at + 1)) << "nothing is sent after the loss is seen";
}

TEST(WalkLoop, NoGoalMovesFasterThanTheRateLimit) {
  Fixture f;
  // Without the swing feedback: through the fake's servos, which reach every goal within the period,
  // its loop from the encoders has no lag and rings for a few ticks at the start and at lift-off (with
  // the multibody correction). On darwin-sim's robot no goal is held back in any mode (closed-loop
  // test ClosedLoop.WalksForwardAtTenCentimetresPerSecondForThirtySeconds).
  f.config.swing_feedback = {};
  ASSERT_TRUE(f.recreate());
  const auto r = f.walk({forward(0.1, 3)});
  EXPECT_EQ(r.stats.rate_limited_goals, 0) << "walking stays below safety.max_goal_rate";
  f.config.max_goal_rate = 2.0;  // rad/s: below what the walk asks
  ASSERT_TRUE(f.recreate());
  f.robot.sent.clear();
  const auto slow = f.walk({forward(0.1, 3)});
  EXPECT_GT(slow.stats.rate_limited_goals, 0);
  double fastest = 0;
  for (std::size_t k = 1; k < f.robot.sent.size(); ++k)
    for (int i = 0; i < io::kJoints; ++i) fastest = std::max(fastest, std::abs(f.robot.sent[k][i] - f.robot.sent[k - 1][i]));
  EXPECT_LE(fastest, 2.0 * f.config.generator.preview.model.period + 1e-12);
}

TEST(WalkLoop, FallReleasesTheTorque) {
  Fixture f;
  const int fall_at = f.startup_ticks + 100;
  f.robot.script = [&](int n, io::RobotState& s) {
    if (n >= fall_at) s.specific_force_mps2 = {-9.81 * std::sin(1.2), 0, 9.81 * std::cos(1.2)};  // lying at ~70 deg
    return io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 600)});
  EXPECT_EQ(r.exit_code, kExitFell);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.reason.rfind("fall detected (trunk tilt ", 0), 0u) << r.reason;
  EXPECT_EQ(f.robot.releases, 1);
  EXPECT_LT(f.robot.sent.size(), static_cast<std::size_t>(fall_at + 200)) << "the fall must end the walk";
}

TEST(WalkLoop, LogHasOneRowPerWalkingTickAndTheStateEstimateInEveryMode) {
  Fixture f;  // gyro: the estimate is logged though it is not fed back
  ASSERT_EQ(f.config.balance_mode, BalanceMode::Gyro);
  std::string dir = (std::filesystem::temp_directory_path() / "test_walk_loop_XXXXXX").string();
  ASSERT_NE(::mkdtemp(dir.data()), nullptr);
  const std::filesystem::path path = std::filesystem::path(dir) / "walk.csv";
  std::string error;
  ASSERT_TRUE(f.loop->open_log(path.string(), error)) << error;
  const auto r = f.walk({forward(0.1, 2)});
  ASSERT_EQ(r.exit_code, kExitOk) << r.reason;
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  const auto columns = WalkLoop::log_columns();
  EXPECT_EQ(std::count(header.begin(), header.end(), ',') + 1, static_cast<long>(columns.size()));
  EXPECT_EQ(header.rfind("t,zmp_ref_x,", 0), 0u);
  auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (std::size_t p = 0, q; p <= line.size(); p = q + 1) {
      q = line.find(',', p);
      if (q == std::string::npos) q = line.size();
      v.push_back(std::stod(line.substr(p, q - p)));
    }
    ASSERT_EQ(v.size(), columns.size());
    rows.push_back(v);
  }
  ASSERT_EQ(rows.size(), f.robot.sent.size() - static_cast<std::size_t>(f.startup_ticks));
  // t_run of the first walking row: the start-up's periods.
  EXPECT_NEAR(rows.front()[column("t_run")], f.startup_ticks * f.config.generator.preview.model.period, 1e-9);
  // The estimate follows the walk forward. The fake is no physical robot (its IMU feels none of the
  // sway, its servos reach the compliance-offset goals), so the estimate runs ~12 mm behind and up to
  // 15 mm beside the plan (30.5 mm at worst with the multibody correction); a missing or diverging
  // estimate is far outside that.
  double worst = 0;
  for (const auto& row : rows)
    worst = std::max(worst, std::hypot(row[column("com_est_x")] - row[column("com_ref_x")],
                                       row[column("com_est_y")] - row[column("com_ref_y")]));
  EXPECT_GT(rows.back()[column("com_est_x")], 0.1);
  EXPECT_LT(worst, 0.035);
  // The plan's capture point leads its COM by the COM velocity / omega (y sways, x advances), and the
  // two coincide once it stands still at the end.
  const double omega = std::sqrt(f.config.generator.preview.model.gravity / f.config.generator.preview.model.com_height);
  double lead = 0;
  for (const auto& row : rows)
    lead = std::max(lead, std::abs(row[column("cp_ref_y")] - row[column("com_ref_y")]));
  EXPECT_GT(lead, 0.005);
  EXPECT_NEAR(rows.back()[column("cp_ref_x")], rows.back()[column("com_ref_x")], 0.002 / omega + 1e-4);
  EXPECT_NE(rows.back()[column("cp_est_x")], 0.0) << "the estimate's capture point is logged";
  std::filesystem::remove_all(dir);
}

TEST(WalkLoop, WithButtonsItStandsUntilStartWalksUntilStartAndEndsOnlyOnAStopRequest) {
  Fixture f;
  const int s = f.startup_ticks;
  // MODE at +20 (gyro -> fuzzy), START at +50 (walk), START at +350 (stop), stop request at +600.
  f.robot.script = [&](int n, io::RobotState& state) {
    state.cm730_valid = true;
    state.buttons = 0;
    if (n >= s + 20 && n < s + 25) state.buttons = 0x01;
    if ((n >= s + 50 && n < s + 55) || (n >= s + 350 && n < s + 355)) state.buttons = 0x02;
    if (n == s + 600) f.stop = true;
    return io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 600)}, /*buttons=*/true);
  EXPECT_EQ(r.exit_code, kExitOk);
  EXPECT_EQ(r.reason, "interrupted");
  EXPECT_EQ(r.walks, 1);
  EXPECT_EQ(r.balance_mode, BalanceMode::Fuzzy);
  EXPECT_EQ(moving_periods(f, s, 0.02) - moving_periods(f, s + 51, 0.02), 0) << "moved before START";
  EXPECT_GT(moving_periods(f, s + 51), 100) << "START walks";
  // After the second START it finished the step and stood, well before the stop request.
  EXPECT_EQ(moving_periods(f, s + 350 + static_cast<int>(f.config.stop_timeout / 0.01)), 0);
  EXPECT_EQ(f.robot.sent.size(), static_cast<std::size_t>(s + 601)) << "a stop request while standing ends the run at once";
  // The LEDs: ready (gyro), ready (fuzzy), walking, stopping, ready; then, at the end, ready.
  using darwin::protocols::cm730::make_color;
  std::vector<std::uint16_t> heads, eyes;
  for (const auto& i : f.robot.indicators) heads.push_back(i.head), eyes.push_back(i.eye);
  const auto green = make_color(0, 255, 0), blue = make_color(0, 0, 255), cyan = make_color(0, 255, 255);
  EXPECT_EQ(heads, (std::vector<std::uint16_t>{green, green, blue, cyan, green, green}));
  EXPECT_EQ(eyes.front(), make_color(0, 255, 0));
  EXPECT_EQ(eyes.back(), make_color(255, 0, 255));
}

TEST(WalkLoop, ModeButtonChangesWhatTheLoopCommands) {
  // A rolling, pitching trunk while standing: the gyro mode's IMU feedback moves the legs; after MODE
  // (gyro -> preview: no IMU feedback, no u_s) they stay in the standing pose.
  auto run = [](bool press_mode) {
    Fixture f;
    f.config.buttons.modes = {BalanceMode::Gyro, BalanceMode::Preview};
    f.recreate();
    const int s = f.startup_ticks;
    f.robot.script = [&, s](int n, io::RobotState& state) {
      state.cm730_valid = true;
      state.buttons = (press_mode && n >= s + 5 && n < s + 8) ? 0x01 : 0;
      if (n >= s + 10) state.angular_rate_rad_s = {0.3, 0.3, 0};  // rolling and pitching
      if (n == s + 60) f.stop = true;
      return io::HwResult{};
    };
    const auto r = f.walk({forward(0.1, 60)}, true);
    EXPECT_EQ(r.exit_code, kExitOk);
    return max_leg_difference(f.robot.sent.back(), f.standing());
  };
  const double gyro = run(false), preview = run(true);
  EXPECT_GT(gyro, 0.01) << "gyro mode feeds the rate back into the legs";
  EXPECT_LT(preview, 1e-6) << "after MODE (preview) it does not";
}

TEST(WalkLoop, JointFeedbackEverywhereAddsTheGyroFeedbackToTheSupervisorModesButNotToPreview) {
  // Standing (no START), a rolling, pitching trunk: the legs move off the standing pose only where
  // the IMU joint feedback is on (the supervisor modes' own u_s moves them a little too).
  auto run = [](BalanceMode mode, bool everywhere) {
    Fixture f;
    f.config.balance_mode = mode;
    f.config.balance_joint_feedback_everywhere = everywhere;
    f.recreate();
    const int s = f.startup_ticks;
    f.robot.script = [&, s](int n, io::RobotState& state) {
      state.cm730_valid = true;
      state.buttons = 0;
      if (n >= s + 10) state.angular_rate_rad_s = {0.3, 0.3, 0};
      if (n == s + 60) f.stop = true;
      return io::HwResult{};
    };
    const auto r = f.walk({forward(0.1, 60)}, true);
    EXPECT_EQ(r.exit_code, kExitOk) << r.reason;
    return max_leg_difference(f.robot.sent.back(), f.standing());
  };
  const double gyro = run(BalanceMode::Gyro, false);
  for (BalanceMode m : {BalanceMode::Fuzzy, BalanceMode::Lqr}) {
    const double alone = run(m, false), with = run(m, true);
    EXPECT_GT(with - alone, 0.5 * gyro) << to_string(m) << " with it moves the legs like gyro (" << with << " against "
                                        << alone << " rad, gyro " << gyro << ")";
  }
  EXPECT_LT(run(BalanceMode::Preview, true), 1e-6) << "preview never has it";
}

TEST(WalkLoop, FallShowsTheFaultOnTheHeadLed) {
  Fixture f;
  f.robot.script = [&](int n, io::RobotState& state) {
    if (n >= f.startup_ticks + 100) state.specific_force_mps2 = {9.81, 0, 0};  // lying on its front
    return io::HwResult{};
  };
  const auto r = f.walk({forward(0.1, 60)});
  EXPECT_EQ(r.exit_code, kExitFell);
  ASSERT_FALSE(f.robot.indicators.empty());
  EXPECT_EQ(f.robot.indicators.back().head, darwin::protocols::cm730::make_color(255, 0, 0));
}

TEST(WalkSchedule, ParsesCommandsAndPicksTheSegmentOfATime) {
  std::string error;
  const auto a = parse_walk_segment("0.1,0,0@2", 10, error);
  ASSERT_TRUE(a) << error;
  const auto b = parse_walk_segment("0,0,0.3", 5, error);
  ASSERT_TRUE(b) << error;
  EXPECT_EQ(a->command, (WalkCommand{0.1, 0, 0, true}));
  EXPECT_DOUBLE_EQ(b->duration, 5);
  EXPECT_FALSE(parse_walk_segment("0.1,0@2", 10, error));
  EXPECT_NE(error.find("VX,VY,WZ"), std::string::npos) << error;
  EXPECT_FALSE(parse_walk_segment("0.1,0,0@-1", 10, error));
  const std::vector<WalkSegment> s{*a, *b};
  EXPECT_DOUBLE_EQ(schedule_duration(s), 7);
  EXPECT_EQ(command_at(s, 1.99), a->command);
  EXPECT_EQ(command_at(s, 2.0), b->command);
  EXPECT_EQ(command_at(s, 7.0), WalkCommand{});
  EXPECT_NE(check_reachable({2.0, 0, 0, true}, WalkConfig{}.generator).find("max_forward"), std::string::npos);
  EXPECT_EQ(check_reachable(a->command, WalkConfig{}.generator), "");
}
