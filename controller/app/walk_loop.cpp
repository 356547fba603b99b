#include "walk_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "darwin/controller/body_mass.hpp"
#include "darwin/controller/capture_point.hpp"
#include "fsr_zmp.hpp"

namespace darwin::controller::app {

namespace {

struct Gains {
  std::uint8_t p, i, d;
};

io::JointTargets make_targets(const WalkConfig& cfg, const std::array<double, io::kJoints>& pose) {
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
// servo compliance compensation, plus the IMU balance offsets when `balance` is given.
std::array<double, io::kJoints> full_pose(const WalkConfig& cfg, const ComplianceParams& compliance,
                                          const TickOutput& out, const TrunkAttitude* balance = nullptr) {
  std::array<double, io::kJoints> pose = cfg.upper_body_pose_rad;
  ComplianceOffsets c = compliance_offsets(out, cfg.generator.leg, compliance);
  if (balance) {
    const BalanceOffsets b = balance_offsets(*balance, cfg.balance, c.load_left);
    for (int j = 0; j < kLegJointCount; ++j) c.left[j] += b.left[j], c.right[j] += b.right[j];
  }
  const auto legs = compensated_servo_angles(out, c);
  for (int k = 0; k < 12; ++k) pose[6 + k] = legs[k];
  return pose;
}

bool closes_loop(BalanceMode m) { return m == BalanceMode::Fuzzy || m == BalanceMode::Lqr || m == BalanceMode::FuzzyStep; }
bool uses_fuzzy(BalanceMode m) { return m == BalanceMode::Fuzzy || m == BalanceMode::FuzzyStep; }
bool uses_gyro(BalanceMode m) { return m == BalanceMode::Gyro || m == BalanceMode::GyroStep; }
bool steps_to_recover(BalanceMode m) { return m == BalanceMode::GyroStep || m == BalanceMode::FuzzyStep; }

}  // namespace

std::unique_ptr<WalkLoop> WalkLoop::create(const WalkConfig& cfg, std::string& error) {
  auto refuse = [&error](std::string message) {
    error = std::move(message);
    return std::unique_ptr<WalkLoop>{};
  };
  auto supervisor = FuzzySupervisor::create(cfg.fuzzy);
  if (!supervisor) return refuse("config: fuzzy: " + supervisor.error());
  PatternGeneratorParams generator_params = cfg.generator;
  generator_params.upper_body = cfg.upper_body_pose_rad;  // body.com_model links: the arms and head as held
  auto generator = WalkingPatternGenerator::create(generator_params);
  if (!generator) return refuse("config: " + generator.error());
  const double T = generator->period();
  auto trunk = AttitudeFilter::create(T, cfg.tilt_filter_time_constant);
  if (!trunk) return refuse("config: tilt_filter_time_constant: " + trunk.error());
  generator->reset();
  const TickOutput standing = generator->tick({});
  // The estimator's lumped-mass COM model is calibrated so that, standing with the arms and head as
  // held, it gives the link-by-link mass model's COM. Calibrated to the plan's com_offset instead (the
  // mass data with the arms down and lumped legs) it put the estimate 8.8 mm ahead of the true COM.
  ServoAngles standing_pose = cfg.upper_body_pose_rad;
  for (int k = 0; k < 12; ++k) standing_pose[6 + k] = standing.servo_angles[k];
  const Eigen::Vector3d standing_com = body_com(BodyMassModel{}, standing_pose);
  StateEstimatorParams est;
  est.filter.com_height = cfg.generator.preview.model.com_height;
  est.filter.period = T;
  est.filter.gravity = cfg.generator.preview.model.gravity;
  est.attitude_time_constant = cfg.tilt_filter_time_constant;
  est.leg = cfg.generator.leg;
  est.fsr_min_total = cfg.fsr.min_total_newton;
  est.com.upper_body_com =
      calibrate_upper_body_com(est.com, est.leg, standing.left_leg, standing.right_leg, standing_com);
  auto estimator = StateEstimator::create(est);
  if (!estimator) return refuse("state estimator: " + estimator.error());
  StepAdjusterParams sa = cfg.step_adjust;
  sa.period = T;
  auto adjuster = StepAdjuster::create(sa);
  if (!adjuster) return refuse("config: " + adjuster.error());
  return std::unique_ptr<WalkLoop>(new WalkLoop(cfg, std::move(*generator), std::move(*supervisor), *trunk,
                                                std::move(*estimator), std::move(*adjuster), standing));
}

WalkLoop::WalkLoop(const WalkConfig& cfg, WalkingPatternGenerator generator, FuzzySupervisor supervisor,
                   AttitudeFilter trunk, StateEstimator estimator, StepAdjuster adjuster, const TickOutput& standing)
    : config_(cfg),
      mode_(cfg.balance_mode),
      omega_(lipm_omega(cfg.generator.preview.model.com_height, cfg.generator.preview.model.gravity)),
      compliance_(cfg.compliance_params()),
      generator_(std::move(generator)),
      supervisor_(std::move(supervisor)),
      trunk_(trunk),
      estimator_(std::move(estimator)),
      lag_(cfg.servo_lag_params()),
      swing_feedback_(cfg.swing_feedback, cfg.generator.leg, cfg.generator.limits),
      faults_(cfg.faults),
      adjuster_(std::move(adjuster)),
      standing_(standing) {
  stand_pose_ = full_pose(config_, compliance_, standing_);
  row_.reserve(log_columns().size());
}

std::vector<std::string> WalkLoop::log_columns() {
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
  // Every mode: the state estimate (walk frame), the trunk acceleration a_x / a_y the fuzzy rules are
  // scheduled on, the COM error X = estimate - plan per axis; fuzzy only (zeros otherwise): the nine
  // rule weights w_<a_x term><a_y term> (N, Z, P).
  for (const char* c : {"com_est_x", "com_est_y", "com_est_vx", "com_est_vy", "a_x", "a_y", "X_x_pos", "X_x_vel",
                        "X_x_acc", "X_y_pos", "X_y_vel", "X_y_acc"})
    columns.push_back(c);
  for (const char* i : {"N", "Z", "P"})
    for (const char* l : {"N", "Z", "P"}) columns.push_back(std::string("w_") + i + l);
  // The operator panel (operator_panel.hpp): its state (0 checking, 1 ready, 2 walking, 3 stopping,
  // 4 fault) and balance mode (0 preview, 1 gyro, 2 fuzzy, 3 lqr) for this tick, the CM730 BUTTON and
  // LED registers as read back in this period's BULK_READ (before this tick's LED write, if any).
  for (const char* c : {"panel_state", "balance_mode", "buttons", "led_panel", "led_head", "led_eye"}) columns.push_back(c);
  // Capture points (core/capture_point.hpp), walk frame: of the state estimate (zeros while it is not
  // valid) and of the plan's COM state.
  for (const char* c : {"cp_est_x", "cp_est_y", "cp_ref_x", "cp_ref_y"}) columns.push_back(c);
  // Recovery steps (gyro+step, fuzzy+step; zeros otherwise): the high-passed capture-point error the
  // step adjuster sees, the offset it applies to the landing of step `step_target` (0: none), and
  // how many steps it has moved so far (nominal footsteps: foot_* minus that offset while it lands),
  // how many standing recoveries (a step out of standing) it has begun, how much earlier (s) the
  // target step lands than planned and how many steps have landed sooner.
  for (const char* c : {"cp_err_x", "cp_err_y", "step_offset_x", "step_offset_y", "step_target", "steps_adjusted", "step_outs",
                        "step_hasten", "steps_hastened"})
    columns.push_back(c);
  // The cart-table plan's COM (walk frame): com_ref without the multibody correction (zmp.correction).
  for (const char* c : {"com_cart_x", "com_cart_y"}) columns.push_back(c);
  return columns;
}

bool WalkLoop::open_log(const std::string& path, std::string& error) { return log_.open(path, log_columns(), error); }

bool WalkLoop::exchange(const std::array<double, io::kJoints>& pose) {
  Run& r = run_;
  // Rate limit: no goal moves further than safety.max_goal_rate allows in one period from the last
  // one sent (a guard against a wild jump, well above what walking asks: ~9 rad/s at the hip roll).
  std::array<double, io::kJoints> goals = pose;
  if (r.sent_any) {
    const double step = config_.max_goal_rate * generator_.period();
    for (int i = 0; i < io::kJoints; ++i) {
      const double limited = std::clamp(goals[i], r.last_goals[i] - step, r.last_goals[i] + step);
      if (limited != goals[i]) ++r.stats.rate_limited_goals, goals[i] = limited;
    }
  }
  io::JointTargets targets = make_targets(config_, goals);
  for (int i = 0; i < io::kJoints; ++i)
    if (const double g = faults_.gain_scale(i); g != 1.0)
      targets.p_gain[i] = static_cast<std::uint8_t>(std::max(1.0, std::round(targets.p_gain[i] * g)));
  int clamped = 0;
  const auto result = r.robot->exchange(targets, r.state, &clamped, while_waiting_);
  r.last_goals = goals, r.sent_any = true;
  r.stats.clamped_goals += clamped;
  const FaultVerdict& v = faults_.update(result, r.state);
  if (v.stop_now) return false;
  if (v.recover_servo >= 0) r.robot->set_torque_limit(v.recover_servo, config_.faults.alarm_torque_limit);
  if (v.stop_walking && r.exit_code == kExitOk) r.exit_code = v.exit_code, r.exit_reason = v.reason;
  if (r.state.imu_valid) {
    const auto &f = r.state.specific_force_mps2, &w = r.state.angular_rate_rad_s;
    trunk_.update({f.x, f.y, f.z}, {w.x, w.y, w.z});
  }
  r.stats.overruns += r.clock->wait_next();
  return true;
}

bool WalkLoop::start_up(int move_ticks, int settle_ticks) {
  const auto& start = run_.robot->initial_position_rad();
  for (int k = 1; k <= move_ticks + settle_ticks && !stop_requested(); ++k) {
    const double s = k >= move_ticks ? 1.0 : 0.5 - 0.5 * std::cos(std::numbers::pi * k / move_ticks);
    std::array<double, io::kJoints> pose;
    for (int i = 0; i < io::kJoints; ++i) pose[i] = start[i] + s * (stand_pose_[i] - start[i]);
    if (!exchange(pose)) return false;
  }
  return true;
}

WalkLoop::BalanceTerms WalkLoop::balance_terms(const TickOutput& sent) {
  BalanceTerms b;
  const io::RobotState& state = run_.state;
  EstimatorSensors sensors;
  for (int i = 0; i < 12; ++i) sensors.servo_angles[i] = state.position_rad[6 + i];
  sensors.imu_valid = state.imu_valid;
  sensors.angular_rate = {state.angular_rate_rad_s.x, state.angular_rate_rad_s.y, state.angular_rate_rad_s.z};
  sensors.specific_force = {state.specific_force_mps2.x, state.specific_force_mps2.y, state.specific_force_mps2.z};
  sensors.left = foot_pressure(state.left_foot, config_.fsr.left_cells);
  sensors.right = foot_pressure(state.right_foot, config_.fsr.right_cells);
  estimator_.update(sensors, plan_of(sent));
  const StateEstimate& e = estimator_.estimate();
  if (!e.valid) return b;
  b.err_x = {e.com.x() - sent.com.x(), e.com_velocity.x() - sent.com_velocity.x(),
             e.com_acceleration.x() - sent.com_acceleration.x()};
  b.err_y = {e.com.y() - sent.com.y(), e.com_velocity.y() - sent.com_velocity.y(),
             e.com_acceleration.y() - sent.com_acceleration.y()};
  b.accel = e.trunk_acceleration;
  // The estimate runs in every mode (the log carries it); only fuzzy / lqr feed it back.
  if (!closes_loop(mode_)) return b;
  if (uses_fuzzy(mode_)) {
    const FuzzyOutput f = supervisor_.evaluate(b.accel.x(), b.accel.y(), b.err_x, b.err_y);
    b.input.u_s = f.u_s;
    b.weights = f.weights;
  } else {
    b.input.u_s = supervisor_.crisp(b.err_x, b.err_y);
  }
  // fuzzy+step: while a recovery step moves the plan, the plan's COM is no longer the one the
  // supervisor's error was measured against (step_adjust.supervisor_share).
  if (steps_to_recover(mode_) && adjuster_.recovering(sent.time)) b.input.u_s *= config_.step_adjust.supervisor_share;
  return b;
}

std::array<double, io::kJoints> WalkLoop::pose_for(const TickOutput& out) const {
  // The IMU joint feedback is the gyro modes' (and, with balance.joint_feedback_everywhere, every mode's
  // but preview).
  const bool joint_feedback = uses_gyro(mode_) || (config_.balance_joint_feedback_everywhere && mode_ != BalanceMode::Preview);
  if (!joint_feedback) return full_pose(config_, compliance_, out);
  const io::RobotState& state = run_.state;
  TrunkAttitude attitude;
  if (trunk_.initialised() && state.imu_valid) {
    attitude.roll = trunk_.roll(), attitude.pitch = trunk_.pitch();
    attitude.roll_rate = state.angular_rate_rad_s.x, attitude.pitch_rate = state.angular_rate_rad_s.y;
    attitude.planned_pitch = config_.generator.torso_pitch;
  }
  return full_pose(config_, compliance_, out, &attitude);
}

void WalkLoop::correct_legs(const TickOutput& out, std::array<double, io::kJoints>& pose) {
  const LegOffsets lead = lag_.update(out, generator_.period());
  // Encoders when every leg servo gave a good reading within the last few periods (the fault policy
  // holds the last good one); else the plan (no correction). Not "this period only": on a chained
  // bus one lost reply silences the rest of the chain, and a correction that comes and goes with
  // it makes the goals chatter.
  const io::RobotState& state = run_.state;
  LegAngles left = out.left_leg, right = out.right_leg;
  bool read = true;
  for (int i = 6; i < 18; ++i) read = read && faults_.joint_fresh(i);
  if (read)
    for (int j = 0; j < kLegJointCount; ++j) {
      const auto joint = static_cast<LegJoint>(j);
      // Servo IDs 7..18 are R/L pairs in IK joint order.
      right[j] = servo_to_ik_angle(Foot::Right, joint, state.position_rad[6 + 2 * j]);
      left[j] = servo_to_ik_angle(Foot::Left, joint, state.position_rad[7 + 2 * j]);
    }
  // During a recovery step the push has tipped the robot about its stance sole: the swing foot is
  // placed against the measured tilt too (swing_feedback.tilt), so it lands where the plan says.
  TrunkTilt tilt;
  const bool tilted = steps_to_recover(mode_) && adjuster_.recovering(out.time) && trunk_.initialised() && state.imu_valid;
  if (tilted) tilt = {trunk_.roll(), trunk_.pitch() - config_.generator.torso_pitch};
  const LegTargets t = swing_feedback_.update(out, left, right, tilted ? &tilt : nullptr);
  for (int j = 0; j < kLegJointCount; ++j) {
    const auto joint = static_cast<LegJoint>(j);
    pose[6 + 2 * j] += ik_to_servo_angle(Foot::Right, joint, t.right[j] - out.right_leg[j] + lead.right[j]);
    pose[7 + 2 * j] += ik_to_servo_angle(Foot::Left, joint, t.left[j] - out.left_leg[j] + lead.left[j]);
  }
}

Eigen::Vector2d WalkLoop::measured_zmp(const TickOutput& out) {
  // Cart-table ZMP from the IMU in the walk frame, rotated by the planned torso heading.
  const double g = config_.generator.preview.model.gravity, zc = config_.generator.preview.model.com_height;
  const double yaw = std::atan2(out.torso.linear()(1, 0), out.torso.linear()(0, 0));
  const double ax = trunk_.accel_forward() * std::cos(yaw) - trunk_.accel_left() * std::sin(yaw);
  const double ay = trunk_.accel_forward() * std::sin(yaw) + trunk_.accel_left() * std::cos(yaw);
  Eigen::Vector2d zmp{out.com.x() - zc / g * ax, out.com.y() - zc / g * ay};
  // With FSR feet, their centre of pressure is the better measurement (no model, no tilt estimate).
  if (const auto cop = fsr_zmp(run_.state, out.left_foot, out.right_foot, config_.fsr)) {
    zmp = {cop->x, cop->y};
    ++run_.fsr_samples;
  }
  return zmp;
}

void WalkLoop::fill_row(double t, double t_run, const WalkCommand& command, const BalanceTerms& b,
                        const TickOutput& out, const Eigen::Vector2d& zmp_meas,
                        const std::array<double, io::kJoints>& pose, const OperatorPanel& panel) {
  const io::RobotState& state = run_.state;
  row_.assign({t, out.zmp_reference.x(), out.zmp_reference.y(), out.com.x(), out.com.y(), zmp_meas.x(), zmp_meas.y(),
               b.input.u_s.x(), b.input.u_s.y(), static_cast<double>(out.phase), command.vx, command.vy,
               command.yaw_rate, trunk_.roll(), trunk_.pitch(), state.imu_valid ? 1.0 : 0.0,
               static_cast<double>(state.devices_answered), t_run});
  row_.insert(row_.end(), pose.begin(), pose.end());
  row_.insert(row_.end(), out.servo_angles.begin(), out.servo_angles.end());
  row_.insert(row_.end(), state.load_fraction.begin() + 6, state.load_fraction.begin() + 18);
  for (const FootState* f : {&out.left_foot, &out.right_foot})
    row_.insert(row_.end(), {f->position.x(), f->position.y(), f->position.z(), f->yaw});
  const StateEstimate& e = estimator_.estimate();
  const bool est = e.valid;
  row_.insert(row_.end(), {est ? e.com.x() : 0.0, est ? e.com.y() : 0.0, est ? e.com_velocity.x() : 0.0,
                           est ? e.com_velocity.y() : 0.0, b.accel.x(), b.accel.y(), b.err_x(0), b.err_x(1),
                           b.err_x(2), b.err_y(0), b.err_y(1), b.err_y(2)});
  row_.insert(row_.end(), b.weights.begin(), b.weights.end());
  const io::Indicators& leds = state.indicators;
  row_.insert(row_.end(), {static_cast<double>(panel.state()), static_cast<double>(mode_), static_cast<double>(state.buttons),
                           static_cast<double>(leds.panel), static_cast<double>(leds.head), static_cast<double>(leds.eye)});
  const Eigen::Vector2d cp_est = est ? capture_point(e.com.head<2>(), e.com_velocity.head<2>(), omega_) : Eigen::Vector2d::Zero();
  const Eigen::Vector2d cp_ref = capture_point(out.com.head<2>(), out.com_velocity.head<2>(), omega_);
  row_.insert(row_.end(), {cp_est.x(), cp_est.y(), cp_ref.x(), cp_ref.y()});
  const StepAdjusterState& sa = adjuster_.state();
  row_.insert(row_.end(), {sa.error.x(), sa.error.y(), sa.offset.x(), sa.offset.y(), static_cast<double>(sa.target_index),
                           static_cast<double>(sa.adjusted_steps), static_cast<double>(sa.step_outs), sa.hasten,
                           static_cast<double>(sa.hastened_steps)});
  row_.insert(row_.end(), {out.cart_table_com.x(), out.cart_table_com.y()});
  row_pending_ = true;
}

void WalkLoop::show(const OperatorPanel& panel) {
  const io::Indicators want = panel.indicators();
  if (run_.shown && *run_.shown == want) return;
  if (run_.robot->set_indicators(want).ok()) run_.shown = want;
}

void WalkLoop::write_pending_row() {
  if (!row_pending_) return;
  row_pending_ = false;
  if (!log_.row(row_)) {
    run_.log_error = log_.error();
    log_.close();
    if (run_.exit_code == kExitOk) run_.exit_code = kExitUsage, run_.exit_reason = "log write failed";
  }
}

WalkResult WalkLoop::lost(const std::string& what) {
  WalkResult r;
  r.exit_code = faults_.verdict().stop_now ? faults_.verdict().exit_code : kExitBus;
  r.reason = what;
  r.completed = false;
  r.log_error = run_.log_error;
  r.balance_mode = mode_;
  r.walks = run_.walks;
  r.stats = run_.stats;
  r.stats.faults = faults_.counts();
  r.stats.adjusted_steps = adjuster_.state().adjusted_steps;
  r.stats.step_outs = adjuster_.state().step_outs;
  r.stats.bus = run_.robot->bus_stats();
  return r;
}

WalkResult WalkLoop::finish() {
  Run& r = run_;
  WalkResult out;
  out.exit_code = r.exit_code;
  out.reason = r.exit_reason;
  out.log_error = r.log_error;
  out.balance_mode = mode_;
  out.walks = r.walks;
  out.stats = r.stats;
  out.stats.faults = faults_.counts();
  out.stats.adjusted_steps = adjuster_.state().adjusted_steps;
  out.stats.step_outs = adjuster_.state().step_outs;
  out.stats.zmp_from_fsr = r.fsr_samples > r.zmp_samples / 2;
  out.stats.zmp_rms_m = r.zmp_samples ? std::sqrt(r.zmp_err_sq / static_cast<double>(r.zmp_samples)) : 0.0;
  out.stats.u_s_rms = r.u_s_samples ? std::sqrt(r.u_s_sq / static_cast<double>(r.u_s_samples)) : 0.0;
  out.stats.bus = r.robot->bus_stats();
  return out;
}

WalkResult WalkLoop::run(io::Robot& robot, std::span<const WalkSegment> schedule, const WalkLoopOptions& options) {
  const double T = generator_.period();
  run_ = Run{};
  run_.robot = &robot;
  run_.stop = options.stop;
  run_.clock.emplace(options.clock, T);
  run_.exit_reason = "schedule done";
  faults_ = FaultPolicy(config_.faults);
  adjuster_.reset();
  trunk_.reset();
  estimator_.reset();
  lag_.reset();
  swing_feedback_.reset();
  row_pending_ = false;
  while_waiting_ = {};

  const int move_ticks = static_cast<int>(std::ceil(config_.startup_move_time / T));
  const int settle_ticks = static_cast<int>(std::ceil(config_.startup_settle_time / T));
  if (!start_up(move_ticks, settle_ticks)) {
    const std::string& why = faults_.verdict().reason;
    const std::string prefix = "lost the robot: ";
    return lost(why.rfind(prefix, 0) == 0 ? "lost the robot during start-up: " + why.substr(prefix.size())
                                          : why + " (during start-up)");
  }

  // Walk the schedule, then finish the step and stand (operator_panel.hpp: with buttons, START
  // walks it, START stops it, MODE picks the balance mode, only a stop request ends the run).
  generator_.reset();
  OperatorPanel panel(config_.buttons, options.buttons, config_.balance_mode);
  mode_ = panel.mode();
  const double schedule_end = schedule_duration(schedule);
  double walk_began = options.buttons ? -1 : 0;  // controller time the schedule started at
  double stop_began = -1;
  run_.walks = options.buttons ? 0 : 1;
  show(panel);
  // The plan whose pose the last bus read answered (the estimator compares the read with it).
  TickOutput sent = standing_;
  while_waiting_ = [this] { write_pending_row(); };
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * T;
    run_.stats.walked_s = t + T;
    WalkCommand command;
    if (panel.state() == PanelState::Walking) command = command_at(schedule, t - walk_began);
    BalanceTerms balance = balance_terms(sent);
    balance.input.command = command;
    // Recovery steps: the capture-point error (estimate - plan) moves the next landing.
    if (steps_to_recover(mode_) && estimator_.estimate().valid) {
      const Eigen::Vector2d error(balance.err_x(0) + balance.err_x(1) / omega_, balance.err_y(0) + balance.err_y(1) / omega_);
      balance.input.retarget = adjuster_.update(t, error, generator_.planner().steps());
      balance.input.step_out = adjuster_.take_step_out();  // standing: step towards the push
      balance.input.hasten = adjuster_.take_hasten();      // the foot in flight lands sooner
    }
    const TickOutput out = generator_.tick(balance.input);
    if (out.retarget_refused) adjuster_.refused();
    sent = out;
    if (out.phase != GaitPhase::Standing) run_.u_s_sq += balance.input.u_s.squaredNorm(), ++run_.u_s_samples;
    if (out.status != TickStatus::Ok && run_.exit_code == kExitOk) {
      run_.exit_code = kExitRobot;
      run_.exit_reason = std::string("pattern generator: ") + to_string(out.status);
    }
    auto pose = pose_for(out);
    correct_legs(out, pose);
    if (!exchange(pose))
      return lost(faults_.verdict().reason);

    const Eigen::Vector2d zmp_meas = measured_zmp(out);
    if (out.phase != GaitPhase::Standing) {
      run_.zmp_err_sq += std::pow(zmp_meas.x() - out.zmp_reference.x(), 2) + std::pow(zmp_meas.y() - out.zmp_reference.y(), 2);
      ++run_.zmp_samples;
    }
    const auto& steps = generator_.planner().steps();
    if (!steps.empty() && steps.front().index != run_.last_step_index && out.phase == GaitPhase::SingleSupport) {
      run_.last_step_index = steps.front().index;
      ++run_.stats.steps;
    }
    if (log_.is_open())
      fill_row(t, static_cast<double>(move_ticks + settle_ticks + k) * T, command, balance, out, zmp_meas, pose, panel);
    if (trunk_.initialised() && trunk_.tilt() > config_.fall_tilt_rad && run_.exit_code == kExitOk) {
      run_.exit_code = kExitFell;
      run_.exit_reason = "fall detected (trunk tilt " + std::to_string(trunk_.tilt() * 180 / std::numbers::pi) + " deg)";
      break;  // no point finishing a step on the floor
    }

    // The panel sees this period's read: the buttons, and whether the plan now stands still.
    PanelInput in;
    in.buttons = run_.state.cm730_valid ? run_.state.buttons : 0;
    in.stop_requested = stop_requested() || run_.exit_code != kExitOk;
    in.schedule_done = walk_began >= 0 && t + T - walk_began >= schedule_end;
    in.standing = !generator_.planner().walking() && out.phase == GaitPhase::Standing;
    const PanelState before = panel.state();
    if (panel.update(in)) walk_began = t + T, ++run_.walks;
    mode_ = panel.mode();
    if (panel.state() == PanelState::Stopping && before != PanelState::Stopping) stop_began = t + T;
    if (stop_requested() && run_.exit_reason == "schedule done") run_.exit_reason = "interrupted";
    if (panel.finished()) break;
    show(panel);
    if (panel.state() == PanelState::Stopping && t - stop_began > config_.stop_timeout) {
      run_.exit_reason += "; did not come to a stand within safety.stop_timeout";
      break;
    }
  }
  write_pending_row();
  while_waiting_ = {};
  // Safe state: hold the last (standing) pose with torque on; a fallen robot is released instead.
  if (run_.exit_code == kExitFell || run_.exit_code == kExitRobot) {
    panel.fault();
    show(panel);
  } else {
    run_.shown.reset();  // the run is over: ready (or, without buttons, ready to be run again)
    show(OperatorPanel(config_.buttons, true, mode_));
  }
  if (run_.exit_code == kExitFell) robot.release();
  return finish();
}

}  // namespace darwin::controller::app
