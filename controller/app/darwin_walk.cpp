// darwin-walk: the paper's walking controller, driving a DARwIn-OP over a Dynamixel 1.0 bus (the real
// CM730 or darwin-sim; the same code for both). See controller/README.md for the options.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "csv_log.hpp"
#include "fsr_zmp.hpp"
#include "darwin/controller/fuzzy_supervisor.hpp"
#include "darwin/controller/io/dxl_robot.hpp"
#include "darwin/controller/state_estimator.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"
#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "tick_clock.hpp"
#include "walk_config.hpp"

namespace {

using namespace darwin;
using namespace darwin::controller;
namespace p = darwin::protocols;

// Exit codes, documented in controller/README.md.
constexpr int kExitOk = 0, kExitUsage = 2, kExitPort = 3, kExitRobot = 4, kExitFell = 5, kExitBus = 6;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "darwin-walk: %s\n", message.c_str());
  return code;
}

struct WalkSegment {
  WalkCommand command;
  double duration = 0;
};

// "VX,VY,WZ" or "VX,VY,WZ@SECONDS".
std::optional<WalkSegment> parse_segment(const std::string& text, double default_duration, std::string& error) {
  WalkSegment seg;
  std::string values = text;
  seg.duration = default_duration;
  if (const auto at = text.find('@'); at != std::string::npos) {
    values = text.substr(0, at);
    try {
      std::size_t used = 0;
      seg.duration = std::stod(text.substr(at + 1), &used);
      if (used != text.size() - at - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      error = "--walk '" + text + "': the duration after @ must be a number of seconds";
      return std::nullopt;
    }
  }
  double v[3];
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = values.find(',', pos);
    const std::string field = values.substr(pos, i < 2 ? comma - pos : std::string::npos);
    try {
      std::size_t used = 0;
      v[i] = std::stod(field, &used);
      if (used != field.size() || !std::isfinite(v[i])) throw std::invalid_argument("bad");
    } catch (const std::exception&) {
      error = "--walk '" + text + "': expected VX,VY,WZ (m/s, m/s, rad/s), e.g. 0.1,0,0@10";
      return std::nullopt;
    }
    if (i < 2 && comma == std::string::npos) {
      error = "--walk '" + text + "': expected three comma-separated values VX,VY,WZ";
      return std::nullopt;
    }
    pos = comma + 1;
  }
  if (!(seg.duration > 0)) {
    error = "--walk '" + text + "': duration must be positive";
    return std::nullopt;
  }
  seg.command = {v[0], v[1], v[2], v[0] != 0 || v[1] != 0 || v[2] != 0};
  return seg;
}

// Refuses commands the planner would have to clamp: the user asked for something the robot cannot do.
std::string check_reachable(const WalkCommand& c, const PatternGeneratorParams& g) {
  const auto& lim = g.planner.limits;
  const double t = g.planner.timing.period();
  char buf[256];
  if (c.vx * t > lim.max_forward + 1e-12 || -c.vx * t > lim.max_backward + 1e-12) {
    std::snprintf(buf, sizeof buf, "walk command vx = %.3f m/s needs %.3f m steps; the configured limit is %.3f m (step.max_%s)",
                  c.vx, std::abs(c.vx) * t, c.vx > 0 ? lim.max_forward : lim.max_backward, c.vx > 0 ? "forward" : "backward");
    return buf;
  }
  if (2 * std::abs(c.vy) * t > lim.max_lateral + 1e-12) {
    std::snprintf(buf, sizeof buf, "walk command vy = %.3f m/s needs %.3f m side steps; the configured limit is %.3f m (step.max_lateral)",
                  c.vy, 2 * std::abs(c.vy) * t, lim.max_lateral);
    return buf;
  }
  if (2 * std::abs(c.yaw_rate) * t > lim.max_turn + 1e-12) {
    std::snprintf(buf, sizeof buf, "walk command yaw rate = %.3f rad/s needs %.1f deg turns per step; the configured limit is %.1f deg (step.max_turn_deg)",
                  c.yaw_rate, 2 * std::abs(c.yaw_rate) * t * 180 / std::numbers::pi, lim.max_turn * 180 / std::numbers::pi);
    return buf;
  }
  return {};
}

struct Gains {
  std::uint8_t p, i, d;
};

io::JointTargets make_targets(const app::WalkConfig& cfg, const std::array<double, io::kJoints>& pose) {
  io::JointTargets t;
  t.position_rad = pose;
  for (int i = 0; i < io::kJoints; ++i) {
    const int id = i + 1;
    const bool leg = id >= 7 && id <= 18;
    const bool head = id >= 19;
    // IDs 7..18 are R/L pairs in IK joint order: joint = (id - 7) / 2.
    const Gains g = leg ? Gains{cfg.leg_p((id - 7) / 2), cfg.leg_i_gain, cfg.leg_d_gain}
                        : Gains{head ? cfg.head_p_gain : cfg.arm_p_gain, 0, 0};
    t.p_gain[i] = g.p, t.i_gain[i] = g.i, t.d_gain[i] = g.d;
  }
  return t;
}

// Whole-robot pose (servo angles by ID) for a pattern-generator output, the leg goals offset by the
// servo compliance compensation.
// Balance feedback offsets (from the IMU) are added when `balance` is given.
std::array<double, io::kJoints> full_pose(const app::WalkConfig& cfg, const ComplianceParams& compliance,
                                          const PatternGeneratorParams& gen, const TickOutput& out,
                                          const TrunkAttitude* balance = nullptr) {
  std::array<double, io::kJoints> pose = cfg.upper_body_pose_rad;
  ComplianceOffsets c = compliance_offsets(out, gen.leg, compliance);
  if (balance) {
    const BalanceOffsets b = balance_offsets(*balance, cfg.balance, c.load_left);
    for (int j = 0; j < kLegJointCount; ++j) c.left[j] += b.left[j], c.right[j] += b.right[j];
  }
  const auto legs = compensated_servo_angles(out, c);
  for (int k = 0; k < 12; ++k) pose[6 + k] = legs[k];
  return pose;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"darwin-walk: ZMP preview-control walking for the DARwIn-OP over a Dynamixel 1.0 bus"};
  std::string port, config_path, log_path, clock_name = "realtime";
  std::vector<std::string> walk_args;
  double duration = 10.0;
  std::uint32_t baud = 1'000'000;
  bool print_gains = false;
  std::string balance_arg;
  double timeout_margin_ms = 5.0;
  cli.add_option("--port", port, "serial port or pseudo-tty of the CM730 (or darwin-sim)");
  cli.add_option("--baud", baud, "line rate in bit/s")->check(CLI::Range(9600u, 4'500'000u));
  cli.add_option("--config", config_path, "YAML configuration (see assets/controller/default.yaml)")->check(CLI::ExistingFile);
  cli.add_option("--walk", walk_args, "walk command VX,VY,WZ[@SECONDS] (m/s, m/s, rad/s); repeat for a sequence");
  cli.add_option("--duration", duration, "seconds for a --walk without @SECONDS (default 10)")->check(CLI::PositiveNumber);
  cli.add_option("--log", log_path, "controller CSV log, one row per tick, flushed as it goes");
  cli.add_option("--clock", clock_name, "realtime (default; absolute-time sleeps) or lockstep (free-running, for darwin-sim --clock lockstep)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  cli.add_option("--timeout-margin-ms", timeout_margin_ms,
                 "fixed part of every reply deadline (default 5 ms: USB round trip with a 1 ms FTDI latency timer; "
                 "see hil/README.md). Raise it for a 16 ms latency timer or a loaded machine")
      ->check(CLI::Range(0.1, 1000.0));
  cli.add_option("--balance", balance_arg,
                 "balance loop: preview (preview control alone), gyro (plus IMU joint feedback; default), "
                 "fuzzy (supervisory fuzzy u_s on the state estimate), lqr (its crisp LQR gain); overrides balance.mode")
      ->check(CLI::IsMember({"preview", "gyro", "fuzzy", "lqr"}));
  cli.add_flag("--print-gains", print_gains, "print the preview-control gains and the DARE residual, then exit");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(kExitUsage, std::string(e.what()) + " (see --help)");
  }

  app::WalkConfig cfg;
  if (!config_path.empty())
    if (auto err = app::load_walk_config(config_path, cfg); !err.empty()) return fail(kExitUsage, err);
  if (!balance_arg.empty()) app::parse_balance_mode(balance_arg, cfg.balance_mode);  // checked by CLI11
  if (auto err = app::validate(cfg); !err.empty()) return fail(kExitUsage, "config: " + err);
  const app::BalanceMode balance_mode = cfg.balance_mode;
  const bool closes_loop = balance_mode == app::BalanceMode::Fuzzy || balance_mode == app::BalanceMode::Lqr;
  auto supervisor = FuzzySupervisor::create(cfg.fuzzy);
  if (!supervisor) return fail(kExitUsage, "config: fuzzy: " + supervisor.error());
  auto generator = WalkingPatternGenerator::create(cfg.generator);
  const ComplianceParams compliance = cfg.compliance_params();
  if (!generator) return fail(kExitUsage, "config: " + generator.error());
  if (print_gains) {
    std::printf("%s\n", format_gains(generator->preview().gains(), 16).c_str());
    return kExitOk;
  }
  if (port.empty()) return fail(kExitUsage, "--port is required (the CM730's serial port or darwin-sim's pty)");

  std::vector<WalkSegment> schedule;
  for (const auto& w : walk_args) {
    std::string err;
    auto seg = parse_segment(w, duration, err);
    if (!seg) return fail(kExitUsage, err);
    if (auto reach = check_reachable(seg->command, cfg.generator); !reach.empty()) return fail(kExitUsage, reach);
    schedule.push_back(*seg);
  }
  if (schedule.empty()) schedule.push_back({WalkCommand{}, duration});  // stand for --duration

  app::CsvLog run_log;
  std::vector<std::string> columns{"t", "zmp_ref_x", "zmp_ref_y", "com_ref_x", "com_ref_y", "zmp_meas_x", "zmp_meas_y",
                                   "u_s_x", "u_s_y", "phase", "cmd_vx", "cmd_vy", "cmd_wz", "roll_est", "pitch_est",
                                   "imu_valid", "joints_valid", "t_run"};
  for (int i = 0; i < io::kJoints; ++i) columns.push_back("q_cmd_" + std::to_string(i + 1));
  // Leg joints as planned, before the compliance offsets (q_cmd = q_plan + offset).
  for (int i = 7; i <= 18; ++i) columns.push_back("q_plan_" + std::to_string(i));
  // Leg servo PRESENT_LOAD (fraction of max torque, positive = CCW) as read this period.
  for (int i = 7; i <= 18; ++i) columns.push_back("load_" + std::to_string(i));
  // Planned sole frames (walk frame): what a foot-relative CoP or ZMP error is measured against.
  for (const char* f : {"foot_l_", "foot_r_"})
    for (const char* c : {"x", "y", "z", "yaw"}) columns.push_back(std::string(f) + c);
  // Balance modes fuzzy / lqr (zeros otherwise): the state estimate (walk frame), the trunk
  // acceleration a_x / a_y the rules are scheduled on, the COM error X = estimate - plan per axis,
  // and the nine rule weights w_<a_x term><a_y term> (N, Z, P; zeros in lqr).
  for (const char* c : {"com_est_x", "com_est_y", "com_est_vx", "com_est_vy", "a_x", "a_y", "X_x_pos", "X_x_vel",
                        "X_x_acc", "X_y_pos", "X_y_vel", "X_y_acc"})
    columns.push_back(c);
  for (const char* i : {"N", "Z", "P"})
    for (const char* l : {"N", "Z", "P"}) columns.push_back(std::string("w_") + i + l);
  if (!log_path.empty()) {
    std::string err;
    if (!run_log.open(log_path, columns, err)) return fail(kExitUsage, err);
  }

  hil::SerialOptions link_options;
  link_options.baud = baud;
  auto opened = hil::SerialLink::open(port, link_options);
  if (!opened.link) return fail(kExitPort, opened.status.message);
  hil::BusMasterConfig bus_config;
  bus_config.timing.margin = std::chrono::microseconds(static_cast<std::int64_t>(timeout_margin_ms * 1000));
  hil::BusMaster bus(*opened.link, bus_config);
  io::DxlRobotConfig robot_config;
  robot_config.imu = cfg.imu;
  io::DxlRobot robot(bus, robot_config);
  if (auto r = robot.connect(); !r.ok()) return fail(kExitRobot, r.message);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const double T = generator->period();
  const auto mode = clock_name == "lockstep" ? app::ClockMode::Lockstep : app::ClockMode::Realtime;
  app::TickClock clock(mode, T);
  auto attitude_filter = AttitudeFilter::create(T, cfg.tilt_filter_time_constant);
  if (!attitude_filter) return fail(kExitUsage, "config: tilt_filter_time_constant: " + attitude_filter.error());
  AttitudeFilter& trunk = *attitude_filter;
  io::RobotState state;
  int bus_failures = 0, overruns = 0, clamped_total = 0;
  std::string bus_error;

  // Work done while the robot answers (set for the walk below: the previous tick's log row).
  std::function<void()> while_waiting;
  // One period on the bus: write the pose and read the sensors in one exchange (the SYNC_WRITE and
  // the BULK_READ leave in one write), keep the estimator current.
  auto exchange = [&](const std::array<double, io::kJoints>& pose) -> bool {
    int clamped = 0;
    auto r = robot.exchange(make_targets(cfg, pose), state, &clamped, while_waiting);
    clamped_total += clamped;
    if (!r.ok()) {
      bus_error = r.message;
      if (r.status == io::HwStatus::LinkLost) {
        bus_failures = 1;  // the port is gone: waiting for more periods cannot help
        return false;
      }
      if (++bus_failures >= cfg.max_consecutive_bus_failures) return false;
    } else {
      bus_failures = 0;
    }
    if (state.imu_valid) {
      const auto &f = state.specific_force_mps2, &w = state.angular_rate_rad_s;
      trunk.update({f.x, f.y, f.z}, {w.x, w.y, w.z});
    }
    overruns += clock.wait_next();
    return true;
  };

  // Glide from wherever the servos are to the standing pose, then settle (framework start-up §6.1).
  generator->reset();
  const TickOutput standing = generator->tick({});
  // State estimator (fuzzy / lqr): its lumped-mass COM model is calibrated so that the standing pose
  // gives the pattern generator's com_offset, so that the plan and the estimate agree on where the
  // COM is in the torso (the model alone differs by ~1 mm, which would be a constant error X).
  StateEstimatorParams est_params;
  est_params.filter.com_height = cfg.generator.preview.model.com_height;
  est_params.filter.period = T;
  est_params.filter.gravity = cfg.generator.preview.model.gravity;
  est_params.attitude_time_constant = cfg.tilt_filter_time_constant;
  est_params.leg = cfg.generator.leg;
  est_params.fsr_min_total = cfg.fsr.min_total_newton;
  est_params.com.upper_body_com = calibrate_upper_body_com(est_params.com, est_params.leg, standing.left_leg,
                                                           standing.right_leg, cfg.generator.com_offset);
  auto estimator = StateEstimator::create(est_params);
  if (!estimator) return fail(kExitUsage, "state estimator: " + estimator.error());
  const auto stand_pose = full_pose(cfg, compliance, cfg.generator, standing);
  const auto& start = robot.initial_position_rad();
  const int move_ticks = static_cast<int>(std::ceil(cfg.startup_move_time / T));
  const int settle_ticks = static_cast<int>(std::ceil(cfg.startup_settle_time / T));
  for (int k = 1; k <= move_ticks + settle_ticks && !g_stop; ++k) {
    const double s = k >= move_ticks ? 1.0 : 0.5 - 0.5 * std::cos(std::numbers::pi * k / move_ticks);
    std::array<double, io::kJoints> pose;
    for (int i = 0; i < io::kJoints; ++i) pose[i] = start[i] + s * (stand_pose[i] - start[i]);
    if (!exchange(pose)) return fail(kExitBus, "lost the robot during start-up: " + bus_error);
  }

  // Walk the schedule, then finish the step and stand.
  generator->reset();
  double schedule_end = 0;
  for (const auto& s : schedule) schedule_end += s.duration;
  const double g = cfg.generator.preview.model.gravity, zc = cfg.generator.preview.model.com_height;
  double zmp_err_sq = 0;
  long zmp_samples = 0, steps_seen = 0, fsr_samples = 0;
  double stop_began = -1;
  int exit_code = kExitOk;
  std::string exit_reason = "schedule done";
  std::array<double, io::kJoints> pose = stand_pose;
  // The plan whose pose the last bus read answered (the estimator compares the read with it).
  TickOutput sent = standing;
  double u_s_sq = 0;
  long u_s_samples = 0;
  int last_step_index = 0;
  double walked = 0;  // controller time from the first walking tick to the last one sent
  std::vector<double> row;  // one log row, reused: no allocation per tick once warm
  row.reserve(columns.size());
  // A tick's row is written (and flushed) during the next tick's exchange, while the robot answers,
  // instead of between the answer and the next command; the last one right after the loop.
  bool row_pending = false;
  auto write_pending_row = [&] {
    if (!row_pending) return;
    row_pending = false;
    if (!run_log.row(row)) {
      std::fprintf(stderr, "darwin-walk: %s; stopping the walk\n", run_log.error().c_str());
      run_log.close();
      if (exit_code == kExitOk) exit_code = kExitUsage, exit_reason = "log write failed";
    }
  };
  while_waiting = write_pending_row;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * T;
    walked = t + T;
    WalkCommand command;
    double t_seg = 0;
    bool stopping = g_stop || exit_code != kExitOk;
    if (!stopping) {
      for (const auto& s : schedule) {
        if (t < t_seg + s.duration) { command = s.command; break; }
        t_seg += s.duration;
      }
      if (t >= schedule_end) stopping = true;
    }
    if (stopping) {
      command = WalkCommand{};
      if (stop_began < 0) stop_began = t;
      if (g_stop && exit_reason == "schedule done") exit_reason = "interrupted";
    }
    TickInput in;
    in.command = command;
    // Fuzzy / lqr: estimate the state from the last bus read (the answer to the pose of `sent`),
    // X = estimate - that plan, u_s from the supervisor, before this tick.
    Eigen::Vector3d err_x = Eigen::Vector3d::Zero(), err_y = Eigen::Vector3d::Zero();
    Eigen::Vector2d accel = Eigen::Vector2d::Zero();
    std::array<double, kFuzzyRules> weights{};
    if (closes_loop) {
      EstimatorSensors sensors;
      for (int i = 0; i < 12; ++i) sensors.servo_angles[i] = state.position_rad[6 + i];
      sensors.imu_valid = state.imu_valid;
      sensors.angular_rate = {state.angular_rate_rad_s.x, state.angular_rate_rad_s.y, state.angular_rate_rad_s.z};
      sensors.specific_force = {state.specific_force_mps2.x, state.specific_force_mps2.y, state.specific_force_mps2.z};
      sensors.left = app::foot_pressure(state.left_foot, cfg.fsr.left_cells);
      sensors.right = app::foot_pressure(state.right_foot, cfg.fsr.right_cells);
      estimator->update(sensors, plan_of(sent));
      const StateEstimate& e = estimator->estimate();
      if (e.valid) {
        err_x = {e.com.x() - sent.com.x(), e.com_velocity.x() - sent.com_velocity.x(),
                 e.com_acceleration.x() - sent.com_acceleration.x()};
        err_y = {e.com.y() - sent.com.y(), e.com_velocity.y() - sent.com_velocity.y(),
                 e.com_acceleration.y() - sent.com_acceleration.y()};
        accel = e.trunk_acceleration;
        if (balance_mode == app::BalanceMode::Fuzzy) {
          const FuzzyOutput f = supervisor->evaluate(accel.x(), accel.y(), err_x, err_y);
          in.u_s = f.u_s;
          weights = f.weights;
        } else {
          in.u_s = supervisor->crisp(err_x, err_y);
        }
      }
    }
    const TickOutput out = generator->tick(in);
    sent = out;
    if (out.phase != GaitPhase::Standing) u_s_sq += in.u_s.squaredNorm(), ++u_s_samples;
    if (out.status != TickStatus::Ok && exit_code == kExitOk) {
      exit_code = kExitRobot;
      exit_reason = std::string("pattern generator: ") + to_string(out.status);
    }
    TrunkAttitude attitude;
    if (trunk.initialised() && state.imu_valid) {
      attitude.roll = trunk.roll(), attitude.pitch = trunk.pitch();
      attitude.roll_rate = state.angular_rate_rad_s.x, attitude.pitch_rate = state.angular_rate_rad_s.y;
      attitude.planned_pitch = cfg.generator.torso_pitch;
    }
    // The IMU joint feedback is the gyro mode only.
    pose = full_pose(cfg, compliance, cfg.generator, out, balance_mode == app::BalanceMode::Gyro ? &attitude : nullptr);
    if (!exchange(pose))
      return fail(kExitBus, "lost the robot: " + bus_error +
                                (bus_failures > 1 ? " (" + std::to_string(bus_failures) + " periods in a row)" : ""));

    // Measured ZMP (cart-table, from the IMU) in the world frame, rotated by the planned torso heading.
    const double yaw = std::atan2(out.torso.linear()(1, 0), out.torso.linear()(0, 0));
    const double ax = trunk.accel_forward() * std::cos(yaw) - trunk.accel_left() * std::sin(yaw);
    const double ay = trunk.accel_forward() * std::sin(yaw) + trunk.accel_left() * std::cos(yaw);
    double zmp_meas_x = out.com.x() - zc / g * ax, zmp_meas_y = out.com.y() - zc / g * ay;
    // With FSR feet, their centre of pressure is the better measurement (no model, no tilt estimate).
    if (const auto cop = app::fsr_zmp(state, out.left_foot, out.right_foot, cfg.fsr)) {
      zmp_meas_x = cop->x, zmp_meas_y = cop->y;
      ++fsr_samples;
    }
    if (out.phase != GaitPhase::Standing) {
      zmp_err_sq += std::pow(zmp_meas_x - out.zmp_reference.x(), 2) + std::pow(zmp_meas_y - out.zmp_reference.y(), 2);
      ++zmp_samples;
    }
    const auto& steps = generator->planner().steps();
    if (!steps.empty() && steps.front().index != last_step_index && out.phase == GaitPhase::SingleSupport) {
      last_step_index = steps.front().index;
      ++steps_seen;
    }
    if (run_log.is_open()) {
      row.assign({t, out.zmp_reference.x(), out.zmp_reference.y(), out.com.x(), out.com.y(),
                  zmp_meas_x, zmp_meas_y, in.u_s.x(), in.u_s.y(), static_cast<double>(out.phase),
                  command.vx, command.vy, command.yaw_rate, trunk.roll(), trunk.pitch(),
                  state.imu_valid ? 1.0 : 0.0, static_cast<double>(state.devices_answered),
                  static_cast<double>(move_ticks + settle_ticks + k) * T});
      row.insert(row.end(), pose.begin(), pose.end());
      row.insert(row.end(), out.servo_angles.begin(), out.servo_angles.end());
      row.insert(row.end(), state.load_fraction.begin() + 6, state.load_fraction.begin() + 18);
      for (const FootState* f : {&out.left_foot, &out.right_foot})
        row.insert(row.end(), {f->position.x(), f->position.y(), f->position.z(), f->yaw});
      const StateEstimate& e = estimator->estimate();
      const bool est = closes_loop && e.valid;
      row.insert(row.end(), {est ? e.com.x() : 0.0, est ? e.com.y() : 0.0, est ? e.com_velocity.x() : 0.0,
                             est ? e.com_velocity.y() : 0.0, accel.x(), accel.y(), err_x(0), err_x(1), err_x(2),
                             err_y(0), err_y(1), err_y(2)});
      row.insert(row.end(), weights.begin(), weights.end());
      row_pending = true;
    }
    if (trunk.initialised() && trunk.tilt() > cfg.fall_tilt_rad && exit_code == kExitOk) {
      exit_code = kExitFell;
      exit_reason = "fall detected (trunk tilt " + std::to_string(trunk.tilt() * 180 / std::numbers::pi) + " deg)";
      break;  // no point finishing a step on the floor
    }
    if (stop_began >= 0 && !generator->planner().walking() && out.phase == GaitPhase::Standing) break;
    if (stop_began >= 0 && t - stop_began > cfg.stop_timeout) {
      exit_reason += "; did not come to a stand within safety.stop_timeout";
      break;
    }
  }
  write_pending_row();
  // Safe state: hold the last (standing) pose with torque on; a fallen robot is released instead.
  if (exit_code == kExitFell) robot.release();

  const auto stats = bus.bus_stats();
  std::printf("darwin-walk: %s after %.2f s; %ld steps; ZMP tracking RMS (%s estimate vs reference) %.1f mm; "
              "bus: %llu transactions, %llu retries; %d realtime overruns; %d goals clamped to servo limits; "
              "balance %s, u_s RMS %.3f m/s^3\n",
              exit_reason.c_str(), walked, steps_seen, fsr_samples > zmp_samples / 2 ? "FSR" : "IMU",
              zmp_samples ? 1000.0 * std::sqrt(zmp_err_sq / static_cast<double>(zmp_samples)) : 0.0,
              static_cast<unsigned long long>(stats.transactions), static_cast<unsigned long long>(stats.retries),
              overruns, clamped_total, app::to_string(balance_mode),
              u_s_samples ? std::sqrt(u_s_sq / static_cast<double>(u_s_samples)) : 0.0);
  return exit_code;
}
