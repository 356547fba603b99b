// darwin-walk's configuration: assets/controller/default.yaml must say what the code does without a
// --config (it is the documentation of every key), and bad files must be refused with the key named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "darwin/controller/body_mass.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"
#include "walk_config.hpp"

namespace {

using darwin::controller::app::WalkConfig;

// Every tunable number of a WalkConfig, flattened, so two configurations compare field by field.
std::vector<std::pair<std::string, double>> flatten(const WalkConfig& c) {
  std::vector<std::pair<std::string, double>> v;
  auto add = [&](const std::string& k, double x) { v.emplace_back(k, x); };
  const auto& g = c.generator;
  add("period", g.preview.model.period);
  add("com_height", g.preview.model.com_height);
  add("preview.horizon", g.preview.horizon);
  add("preview.q", g.preview.q_error);
  add("preview.r", g.preview.r_input);
  add("step.single_support", g.planner.timing.single_support);
  add("step.double_support", g.planner.timing.double_support);
  add("step.height", g.swing.lift_height);
  add("step.swing_alpha", g.swing.alpha);
  add("step.landing_speed", g.swing.landing_speed);
  add("step.half_separation", g.planner.half_separation);
  add("step.initial_shift", g.planner.initial_shift_duration);
  add("step.final_shift", g.planner.final_shift_duration);
  add("step.max_forward", g.planner.limits.max_forward);
  add("step.max_backward", g.planner.limits.max_backward);
  add("step.max_lateral", g.planner.limits.max_lateral);
  add("step.max_turn", g.planner.limits.max_turn);
  add("zmp.delta", g.zmp.inward_shift);
  add("zmp.transition", static_cast<double>(g.zmp.transition));
  add("zmp.correction", static_cast<double>(g.zmp_correction));
  add("zmp.multibody_horizon", g.multibody_horizon);
  for (int i = 0; i < 3; ++i) add("body.com_offset." + std::to_string(i), g.com_offset[i]);
  add("body.com_model", static_cast<double>(g.com_model));
  add("body.torso_pitch", g.torso_pitch);
  add("body.reach_margin", g.reach_margin);
  for (int j = 0; j < 6; ++j) add("gains.leg_p." + std::to_string(j), c.leg_p(j));
  add("gains.leg_i", c.leg_i_gain);
  add("gains.leg_d", c.leg_d_gain);
  add("gains.arm_p", c.arm_p_gain);
  add("gains.head_p", c.head_p_gain);
  add("compliance.gain", c.compliance.gain);
  add("compliance.total_mass", c.compliance.total_mass);
  for (int i = 0; i < 4; ++i) add("compliance.leg_mass." + std::to_string(i), c.compliance.leg_mass[i]);
  add("compliance.max_offset", c.compliance.max_offset);
  add("compliance.stall_torque", c.stall_torque);
  add("compliance.velocity_gain", c.velocity_lead_gain);
  add("compliance.no_load_speed", c.no_load_speed);
  add("swing_feedback.placement", c.swing_feedback.placement);
  add("swing_feedback.leveling", c.swing_feedback.leveling);
  const auto& b = c.balance;
  for (const auto& [name, gains] : {std::pair{"hip_roll", b.hip_roll}, {"ankle_roll", b.ankle_roll}, {"hip_pitch", b.hip_pitch},
                                    {"knee", b.knee}, {"ankle_pitch", b.ankle_pitch}, {"swing_hip_roll", b.swing_hip_roll}}) {
    add(std::string("balance.") + name + ".angle", gains.angle);
    add(std::string("balance.") + name + ".rate", gains.rate);
  }
  add("balance.mode", static_cast<double>(c.balance_mode));
  add("balance.max_offset", b.max_offset);
  add("balance.stance_only", b.stance_only);
  add("balance.joint_feedback_everywhere", c.balance_joint_feedback_everywhere);
  const auto& f = c.fuzzy;
  for (const auto& [name, m] : {std::pair{"x", f.x}, {"y", f.y}})
    for (int i = 0; i < 3; ++i) {
      add(std::string("fuzzy.") + name + ".centre." + std::to_string(i), m.centre[i]);
      add(std::string("fuzzy.") + name + ".sigma." + std::to_string(i), m.sigma[i]);
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) add("fuzzy.rule_scale." + std::to_string(i) + "." + std::to_string(j), f.rule_scale[i][j]);
  for (int i = 0; i < 3; ++i) add("fuzzy.q." + std::to_string(i), f.q[i]);
  add("fuzzy.r", f.r);
  add("fuzzy.period", f.model.period);
  add("fuzzy.com_height", f.model.com_height);
  for (int i = 0; i < 20; ++i) add("upper_body." + std::to_string(i + 1), c.upper_body_pose_rad[i]);
  add("imu.gyro_dps_per_count", c.imu.gyro.dps_per_count);
  add("imu.accel_z_sign", c.imu.accel_z_sign);
  for (int i = 0; i < 3; ++i) {
    add("imu.gyro_zero_counts." + std::to_string(i), c.imu.gyro_zero[i]);
    add("imu.accel_zero_counts." + std::to_string(i), c.imu.accel_zero[i]);
    add("imu.accel_counts_per_g." + std::to_string(i), c.imu.accel_counts_per_g[i]);
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j) {
      add("fsr.left." + std::to_string(i) + "." + std::to_string(j), c.fsr.left_cells[i][j]);
      add("fsr.right." + std::to_string(i) + "." + std::to_string(j), c.fsr.right_cells[i][j]);
    }
  add("fsr.min_total_newton", c.fsr.min_total_newton);
  add("startup.move_time", c.startup_move_time);
  add("startup.settle_time", c.startup_settle_time);
  add("safety.fall_tilt", c.fall_tilt_rad);
  add("safety.stop_timeout", c.stop_timeout);
  add("safety.tilt_filter_time_constant", c.tilt_filter_time_constant);
  add("safety.max_consecutive_bus_failures", c.faults.bus_failures);
  add("safety.alarm_torque_limit", c.faults.alarm_torque_limit);
  add("safety.alarm_gain_scale", c.faults.alarm_gain_scale);
  add("safety.max_goal_rate", c.max_goal_rate);
  add("startup.checks", c.startup_checks.enabled);
  add("startup.min_voltage_v", c.startup_checks.min_voltage_v);
  add("startup.cm730_model", c.startup_checks.cm730_model);
  add("startup.servo_model", c.startup_checks.servo_model);
  add("startup.min_servo_firmware", c.startup_checks.min_servo_firmware);
  const auto& sa = c.step_adjust;
  add("step_adjust.trigger", sa.trigger);
  add("step_adjust.gain", sa.gain);
  add("step_adjust.high_pass_time", sa.high_pass_time);
  add("step_adjust.max_forward", sa.max_forward);
  add("step_adjust.max_backward", sa.max_backward);
  add("step_adjust.max_outward", sa.max_outward);
  add("step_adjust.max_inward", sa.max_inward);
  add("step_adjust.max_rate", sa.max_rate);
  add("step_adjust.min_time_to_touchdown", sa.min_time_to_touchdown);
  add("step_adjust.step_out", sa.step_out);
  add("step_adjust.step_out_shift", sa.step_out_shift);
  add("step_adjust.standing_max_forward", sa.standing_max_forward);
  add("step_adjust.standing_max_backward", sa.standing_max_backward);
  add("step_adjust.step_out_sideways", sa.step_out_sideways);
  add("step_adjust.step_out_rearm", sa.step_out_rearm);
  add("step_adjust.recovery_hold", sa.recovery_hold);
  add("step_adjust.supervisor_share", sa.supervisor_share);
  add("step_adjust.max_hasten", sa.max_hasten);
  add("step_adjust.hasten_rate", sa.hasten_rate);
  add("step_adjust.hasten_trigger", sa.hasten_trigger);
  add("step_adjust.min_single_support", sa.min_single_support);
  add("swing_feedback.tilt", c.swing_feedback.tilt);
  add("buttons.mode_bit", c.buttons.mode_bit);
  add("buttons.start_bit", c.buttons.start_bit);
  for (std::size_t i = 0; i < c.buttons.modes.size(); ++i)
    add("buttons.modes." + std::to_string(i), static_cast<int>(c.buttons.modes[i]));
  return v;
}

// One file per call and process: ctest runs these tests as parallel processes, which must not
// overwrite each other's input.
std::string temp_file(const std::string& text) {
  static int count = 0;
  const std::string path = ::testing::TempDir() + "walk_config_test_" + std::to_string(::getpid()) + "_" +
                           std::to_string(count++) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(WalkConfig, DefaultYamlIsWhatTheCodeDoes) {
  const WalkConfig code;
  WalkConfig file;
  ASSERT_EQ(darwin::controller::app::load_walk_config(DARWIN_DEFAULT_WALK_CONFIG, file), "");
  const auto a = flatten(code), b = flatten(file);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Degrees in the file are rounded to 0.01 deg (1.7e-4 rad): relative 1e-3 or absolute 2e-4.
    const double tol = std::max(2e-4, 1e-3 * std::abs(a[i].second));
    EXPECT_NEAR(b[i].second, a[i].second, tol) << a[i].first << ": default.yaml and the code disagree";
  }
}

TEST(WalkConfig, ComparisonNoticesADifferentValue) {
  WalkConfig changed;
  ASSERT_EQ(darwin::controller::app::load_walk_config(temp_file("step: {single_support: 0.3}\n"), changed), "");
  const auto a = flatten(WalkConfig{}), b = flatten(changed);
  int differences = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differences += std::abs(a[i].second - b[i].second) > 1e-9;
  EXPECT_EQ(differences, 1);
}

// The error of parse_walk_config on `text` as a file named walk.yaml ("" when it loads).
std::string error_of(const std::string& text) {
  WalkConfig c;
  return darwin::controller::app::parse_walk_config(text, "walk.yaml", c);
}

// Every problem is one line "FILE:LINE:COLUMN: 'key.path': what" (hil/yaml_config.hpp), as darwin-sim's
// faults file and scenarios.
TEST(WalkConfig, BadFilesNameTheFileLineAndKey) {
  EXPECT_EQ(error_of("step:\n  single_suport: 0.3\n").rfind("walk.yaml:2:3: 'step.single_suport': unknown key (allowed: single_support, ", 0), 0u)
      << error_of("step:\n  single_suport: 0.3\n");
  EXPECT_EQ(error_of("com_height: tall\n"), "walk.yaml:1:13: 'com_height': expected a number, got 'tall'");
  EXPECT_EQ(error_of("com_height: -0.2\n"), "walk.yaml:1:13: 'com_height': must be > 0, got -0.2");
  EXPECT_EQ(error_of("period: 0.5\n"), "walk.yaml:1:9: 'period': must be in (0, 0.1], got 0.5");
  EXPECT_EQ(error_of("gains: {leg_p: 300}\n"), "walk.yaml:1:16: 'gains.leg_p': must be in [0, 254], got 300");
  EXPECT_EQ(error_of("gains: {leg_p: 64.5}\n"), "walk.yaml:1:16: 'gains.leg_p': expected a whole number, got '64.5'");
  EXPECT_EQ(error_of("gains: {leg_p: 64.0}\n"), "");  // a whole number, as before
  EXPECT_EQ(error_of("gains: {leg_p: [1, 2]}\n"),
            "walk.yaml:1:16: 'gains.leg_p': expected a list of 6 gains [hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll] (or one gain)");
  EXPECT_EQ(error_of("fsr: {cells_left_m: [[0, 0]]}\n"),
            "walk.yaml:1:21: 'fsr.cells_left_m': expected a list of four [x, y] cell positions (FSR1..FSR4)");
  EXPECT_EQ(error_of("fuzzy:\n  x:\n    sigma: [1.5, 0.0, 1.5]\n"), "walk.yaml:3:18: 'fuzzy.x.sigma[1]': must be > 0, got 0");
  EXPECT_EQ(error_of("fuzzy:\n  y: {centre: [1, 0, 3]}\n"),
            "walk.yaml:2:15: 'fuzzy.y.centre': must be strictly increasing (negative < zero < positive)");
  EXPECT_EQ(error_of("fuzzy:\n  rule_scale: [[1, 1, 1], [1, -1, 1], [1, 1, 1]]\n"),
            "walk.yaml:2:31: 'fuzzy.rule_scale[1][1]': must be >= 0, got -1");
  EXPECT_EQ(error_of("fuzzy: {q: [0, 1, 1]}\n"), "walk.yaml:1:13: 'fuzzy.q[0]': the position error weight must be > 0");
  EXPECT_EQ(error_of("fuzzy: {r: 0}\n"), "walk.yaml:1:12: 'fuzzy.r': must be > 0, got 0");
  EXPECT_EQ(error_of("fuzzy: {x: {centres: [1, 2, 3]}}\n"), "walk.yaml:1:13: 'fuzzy.x.centres': unknown key (allowed: centre, sigma)");
  EXPECT_EQ(error_of("upper_body_deg: {R_KNEE: 3}\n").rfind("walk.yaml:1:18: 'upper_body_deg.R_KNEE': unknown key (allowed: R_SHOULDER_PITCH, ", 0), 0u);
  EXPECT_EQ(error_of("imu: {gyro_zero_counts: [512, 512, 2000]}\n"),
            "walk.yaml:1:36: 'imu.gyro_zero_counts[2]': must be in [0, 1023], got 2000");
  EXPECT_EQ(error_of("imu: {accel_z_sign: 2}\n"), "walk.yaml:1:21: 'imu.accel_z_sign': must be +1 or -1, got 2");
  EXPECT_EQ(error_of("startup: {checks: maybe}\n"), "walk.yaml:1:19: 'startup.checks': expected true or false, got 'maybe'");
  EXPECT_EQ(error_of("compliance: {no_load_speed: 0}\n"), "walk.yaml:1:29: 'compliance.no_load_speed': must be > 0, got 0");
  EXPECT_EQ(error_of("step: {height: 0.02}\nstep: {height: 0.03}\n"), "walk.yaml:2:1: 'step': duplicate key");
  EXPECT_EQ(error_of("- 1\n"), "walk.yaml:1:1: expected a mapping (key: value)");
  EXPECT_EQ(error_of("step: [1, 2\n").rfind("walk.yaml:2:1: YAML syntax error: ", 0), 0u) << error_of("step: [1, 2\n");
  EXPECT_EQ(error_of("balance: {mode: fuzy}\n").rfind("walk.yaml:1:17: 'balance.mode': expected one of preview, gyro, fuzzy, lqr", 0), 0u)
      << error_of("balance: {mode: fuzy}\n");
  EXPECT_NE(error_of("balance: {mode: fuzy}\n").find(", got 'fuzy'"), std::string::npos);
  EXPECT_EQ(error_of("buttons: {modes: [gyro, fast]}\n").rfind("walk.yaml:1:25: 'buttons.modes[1]': expected one of preview, gyro", 0), 0u);
  EXPECT_EQ(error_of("zmp: {correction: kajita}\n"), "walk.yaml:1:19: 'zmp.correction': expected one of none, multibody, got 'kajita'");
  EXPECT_EQ(error_of("zmp: {multibody_horizon: 0}\n"), "walk.yaml:1:26: 'zmp.multibody_horizon': must be > 0, got 0");
  EXPECT_EQ(error_of(""), "");  // an empty file changes nothing
}

TEST(WalkConfig, TheFileLoaderNamesThePath) {
  WalkConfig c;
  const std::string path = temp_file("step:\n  single_suport: 0.3\n");
  EXPECT_EQ(darwin::controller::app::load_walk_config(path, c).rfind(path + ":2:3: 'step.single_suport': unknown key", 0), 0u);
  EXPECT_EQ(darwin::controller::app::load_walk_config("/nonexistent/walk.yaml", c),
            "/nonexistent/walk.yaml: cannot open file (No such file or directory)");
  // The text and the path entry points read the same.
  WalkConfig a, b;
  const std::string text = "step: {single_support: 0.3}\nbalance: {mode: lqr}\n";
  ASSERT_EQ(darwin::controller::app::load_walk_config(temp_file(text), a), "");
  ASSERT_EQ(darwin::controller::app::parse_walk_config(text, "x.yaml", b), "");
  EXPECT_EQ(flatten(a), flatten(b));
}

TEST(WalkConfig, LandingKeysAreReadAndChecked) {
  using darwin::controller::app::load_walk_config;
  using darwin::controller::app::validate;
  WalkConfig c;
  ASSERT_EQ(load_walk_config(temp_file("step: {landing_speed: 0.05}\ncompliance: {velocity_gain: 0.5, no_load_speed: 6.0}\n"
                                       "swing_feedback: {placement: 0.25, leveling: 0}\n"), c), "");
  EXPECT_EQ(c.generator.swing.landing_speed, 0.05);
  EXPECT_EQ(c.velocity_lead_gain, 0.5);
  EXPECT_EQ(c.swing_feedback.placement, 0.25);
  EXPECT_EQ(c.swing_feedback.leveling, 0.0);
  // tau = 2 pi / (P w0): P = 64 at 6 rad/s.
  EXPECT_NEAR(c.servo_lag_params().time_constant[3], 2 * 3.14159265 / (64 * 6.0), 1e-6);
  EXPECT_EQ(validate(c), "");
  auto refused = [](const std::string& yaml) {
    WalkConfig bad;
    const auto err = load_walk_config(temp_file(yaml), bad);
    return err.empty() ? validate(bad) : err;
  };
  EXPECT_NE(refused("swing_feedback: {placement: 1.5}\n").find("swing_feedback"), std::string::npos);
  EXPECT_NE(refused("swing_feedback: {leveling: -0.1}\n").find("swing_feedback"), std::string::npos);
  EXPECT_NE(refused("swing_feedback: {lift: 1}\n").find("'swing_feedback.lift': unknown key"), std::string::npos);
  EXPECT_NE(refused("step_adjust: {max_hasten: 0.5}\n").find("'step_adjust.max_hasten'"), std::string::npos);
  EXPECT_NE(refused("step_adjust: {hasten_rate: 0}\n").find("'step_adjust.hasten_rate'"), std::string::npos);
  EXPECT_NE(refused("step_adjust: {min_single_support: -1}\n").find("'step_adjust.min_single_support'"), std::string::npos);
  // (0, 1]: the reader itself refuses 0 and takes 1.
  EXPECT_NE(refused("step_adjust: {step_out_shift: 0}\n").find("'step_adjust.step_out_shift'"), std::string::npos);
  EXPECT_EQ(refused("step_adjust: {step_out_shift: 1.0}\n"), "");
  EXPECT_NE(refused("compliance: {velocity_gain: 3}\n").find("velocity_gain"), std::string::npos);
  EXPECT_NE(refused("compliance: {no_load_speed: 0}\n").find("'compliance.no_load_speed': must be > 0"), std::string::npos);
}

TEST(WalkConfig, BalanceModeIsRead) {
  using darwin::controller::app::BalanceMode;
  EXPECT_EQ(WalkConfig{}.balance_mode, BalanceMode::Lqr);
  for (const auto m : {BalanceMode::Preview, BalanceMode::Gyro, BalanceMode::Fuzzy, BalanceMode::Lqr}) {
    WalkConfig c;
    ASSERT_EQ(darwin::controller::app::load_walk_config(
                  temp_file(std::string("balance: {mode: ") + darwin::controller::app::to_string(m) + "}\n"), c), "");
    EXPECT_EQ(c.balance_mode, m);
  }
}

TEST(WalkConfig, FuzzyKeysAreRead) {
  WalkConfig c;
  ASSERT_EQ(darwin::controller::app::load_walk_config(
                temp_file("period: 0.005\nfuzzy:\n  x: {centre: [-2, 0.5, 2], sigma: [1, 2, 3]}\n"
                          "  rule_scale: [[1, 2, 3], [4, 5, 6], [7, 8, 9]]\n  q: [2, 0.5, 0.25]\n  r: 2.0e-6\n"),
                c),
            "");
  EXPECT_EQ(c.fuzzy.x.centre[1], 0.5);
  EXPECT_EQ(c.fuzzy.x.sigma[2], 3.0);
  EXPECT_EQ(c.fuzzy.y.sigma[2], 1.5);  // untouched default
  EXPECT_EQ(c.fuzzy.rule_scale[1][2], 6.0);
  EXPECT_EQ(c.fuzzy.rule_scale[2][0], 7.0);
  EXPECT_EQ(c.fuzzy.q[2], 0.25);
  EXPECT_EQ(c.fuzzy.r, 2e-6);
  EXPECT_EQ(c.fuzzy.model.period, 0.005);  // follows the control period
  WalkConfig d;
  ASSERT_EQ(darwin::controller::app::load_walk_config(DARWIN_DEFAULT_WALK_CONFIG, d), "");
  auto s = darwin::controller::FuzzySupervisor::create(d.fuzzy);
  ASSERT_TRUE(s) << s.error();
  EXPECT_NEAR(s->lqr_gain()[0], 904.84, 0.05);
}

// What Kajita's second preview stage would correct, for the plan darwin-walk makes by default: the
// multibody ZMP of the planned motion (every link's mass moving as the pose sequence says, arms and
// head as held; body_mass.hpp) against the ZMP reference the cart-table plan was made for, over an 8 s
// walk at 0.1 m/s. Lumped: the plan's COM is not the mass model's, and that ZMP runs behind the
// reference by about as much. Links: no offset; what is left is the swing leg's and the torso's
// accelerations in single support, about 10 mm. Kajita's second preview stage (zmp.correction multibody)
// removes both. docs/results.md compares this with the robot's CoP.
TEST(WalkConfig, ThePlannedMotionsMultibodyZmpAgainstItsReference) {
  using namespace darwin::controller;
  struct Stats {
    double ss_x = 0, ss_y = 0, ds_x = 0, ds_y = 0, mean_x = 0;
  };
  using Correction = PatternGeneratorParams::ZmpCorrection;
  auto measure = [](PatternGeneratorParams::ComModel model, Correction correction = Correction::None) {
    const WalkConfig cfg;
    PatternGeneratorParams p = cfg.generator;
    p.com_model = model;
    p.zmp_correction = correction;
    p.upper_body = cfg.upper_body_pose_rad;  // as WalkLoop holds the arms and head
    auto created = WalkingPatternGenerator::create(p);
    EXPECT_TRUE(created) << created.error();
    WalkingPatternGenerator g = std::move(*created);
    g.reset();
    std::vector<BodyMassPoints> points;
    std::vector<TickOutput> out;
    TickInput in;
    in.command.walk = true;
    in.command.vx = 0.1;
    for (int k = 0; k < 900; ++k) {
      out.push_back(g.tick(in));
      points.push_back(body_mass_points(p.body, with_legs(p.upper_body, out.back().servo_angles), out.back().torso));
    }
    Stats s;
    int n_ss = 0, n_ds = 0;
    for (std::size_t k = 100; k + 1 < out.size(); ++k) {  // from 1 s: walking
      EXPECT_EQ(out[k].status, TickStatus::Ok);
      const Eigen::Vector2d e =
          multibody_zmp(p.body, points[k - 1], points[k], points[k + 1], g.period()) - out[k].zmp_reference;
      if (out[k].phase == GaitPhase::SingleSupport) s.ss_x += e.x() * e.x(), s.ss_y += e.y() * e.y(), ++n_ss;
      if (out[k].phase == GaitPhase::DoubleSupport) s.ds_x += e.x() * e.x(), s.ds_y += e.y() * e.y(), ++n_ds;
      s.mean_x += e.x();
    }
    EXPECT_GT(n_ss, 500);
    EXPECT_GT(n_ds, 100);
    s.ss_x = std::sqrt(s.ss_x / n_ss), s.ss_y = std::sqrt(s.ss_y / n_ss);
    s.ds_x = std::sqrt(s.ds_x / n_ds), s.ds_y = std::sqrt(s.ds_y / n_ds);
    s.mean_x /= n_ss + n_ds;
    return s;
  };
  const Stats lumped = measure(PatternGeneratorParams::ComModel::Lumped);
  const Stats links = measure(PatternGeneratorParams::ComModel::Links);
  const Stats corrected = measure(PatternGeneratorParams::ComModel::Lumped, Correction::Multibody);
  auto print = [](const char* name, const Stats& s) {
    std::printf("planned motion's multibody ZMP - ZMP reference, %s: RMS x / y single support %.1f / %.1f mm, "
                "double support %.1f / %.1f mm; mean x %+.1f mm\n",
                name, 1e3 * s.ss_x, 1e3 * s.ss_y, 1e3 * s.ds_x, 1e3 * s.ds_y, 1e3 * s.mean_x);
  };
  print("lumped", lumped);
  print("links", links);
  print("lumped + zmp.correction multibody", corrected);
  EXPECT_LT(lumped.mean_x, -0.005);  // the lumped COM is behind the mass model's
  EXPECT_LT(std::abs(links.mean_x), 0.002);
  EXPECT_LT(std::hypot(links.ds_x, links.ds_y), 0.006);  // the cart-table plan holds in double support
  const double links_ss = std::hypot(links.ss_x, links.ss_y);
  EXPECT_LT(links_ss, 0.013);  // and is about 10 mm off in single support,
  EXPECT_GT(links_ss, 0.005);  // which is what a second preview stage would remove,
  // and does, for the most part: the corrected plan's multibody ZMP is within about 3 mm RMS of its
  // reference. What is left is the linearisation: a COM correction moves the torso, and the mass
  // model's COM only ~75 % as far (the legs stay with the feet), so a quarter of the offset stays.
  EXPECT_LT(std::abs(corrected.mean_x), 0.3 * std::abs(lumped.mean_x));
  EXPECT_LT(std::hypot(corrected.ss_x, corrected.ss_y), 0.3 * std::hypot(lumped.ss_x, lumped.ss_y));
  EXPECT_LT(std::hypot(corrected.ds_x, corrected.ds_y), 0.6 * std::hypot(lumped.ds_x, lumped.ds_y));
}
