#pragma once
// darwin-walk's configuration: every parameter of the pattern generator and of the robot I/O, loaded
// from YAML (assets/controller/default.yaml documents each key). Unknown keys are errors (a typo must
// not silently fall back to a default); every error names the file, the line and the key.
#include <array>
#include <string>
#include <vector>

#include "darwin/controller/balance.hpp"
#include "darwin/controller/compliance.hpp"
#include "darwin/controller/fuzzy_supervisor.hpp"
#include "darwin/controller/io/dxl_robot.hpp"
#include "darwin/controller/servo_lag.hpp"
#include "darwin/controller/step_adjuster.hpp"
#include "darwin/controller/swing_feedback.hpp"
#include "fault_policy.hpp"
#include "fsr_zmp.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

namespace darwin::controller::app {

// What closes the balance loop (balance.mode, --balance):
//   preview: the preview controller alone, u_s = 0, no IMU joint feedback (the paper's baseline);
//   gyro:    u_s = 0 plus the IMU rate/tilt joint feedback of `balance`;
//   fuzzy:   u_s = sum w_j G_j X from the state estimator (eq. 12), plus that joint feedback while
//            balance_joint_feedback_everywhere;
//   lqr:     u_s = K X with the crisp LQR gain of the fuzzy supervisor, plus the joint feedback likewise
//            (the default: the best tracking measured, pushes level with fuzzy's; docs/results.md).
//   gyro+step, fuzzy+step: gyro or fuzzy plus recovery steps (core/step_adjuster.hpp): a push that
//            moves the capture point past `step_adjust.trigger` moves the next landing.
enum class BalanceMode { Preview, Gyro, Fuzzy, Lqr, GyroStep, FuzzyStep };
const char* to_string(BalanceMode m);
// "preview" | "gyro" | "fuzzy" | "lqr"; false for anything else.
bool parse_balance_mode(const std::string& text, BalanceMode& mode);

// The CM730's MODE and START buttons (`buttons:`; darwin-walk --buttons). Which physical button sets
// BUTTON bit 0 is UNCONFIRMED (the ROBOTIS framework and e-manual say MODE, the firmware source's pin
// names say START), hence the bits are configurable.
struct ButtonParams {
  int mode_bit = 0, start_bit = 1;
  // MODE steps through these balance modes, in order, wrapping round.
  std::vector<BalanceMode> modes{BalanceMode::Preview, BalanceMode::Gyro,     BalanceMode::Fuzzy,
                                 BalanceMode::Lqr,     BalanceMode::GyroStep, BalanceMode::FuzzyStep};
};

struct WalkConfig {
  PatternGeneratorParams generator;
  protocols::ImuConvention imu;
  FsrLayout fsr;  // FSR cell positions (UNCONFIRMED on hardware), for the measured ZMP
  std::uint8_t leg_p_gain = 64, leg_i_gain = 0, leg_d_gain = 0;
  // Per-joint leg P gains (IK joint order hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle
  // roll; both legs); 0 = use leg_p_gain. Set by gains.leg_p as a list.
  std::array<std::uint8_t, 6> leg_p_joint{};
  std::uint8_t leg_p(int joint) const { return leg_p_joint[joint] ? leg_p_joint[joint] : leg_p_gain; }
  std::uint8_t arm_p_gain = 8, head_p_gain = 8;
  // Servo compliance compensation (core/compliance.hpp). Its stiffness is derived from the leg P
  // gains and the stall torque when the walk starts (compliance_params()).
  ComplianceParams compliance;
  double stall_torque = 2.5;        // N m, MX-28 at 12 V (data sheet)
  // Servo velocity lag feed-forward (core/servo_lag.hpp); its time constants follow from the leg P
  // gains and the no-load speed (servo_lag_params()).
  double velocity_lead_gain = 1.0;  // compliance.velocity_gain: 0 disables, 1 = the MX-28 model
  double no_load_speed = 5.76;      // rad/s, MX-28 at 12 V (data sheet: 55 rpm)
  // Swing foot re-targeted from the measured legs (core/swing_feedback.hpp).
  SwingFeedbackParams swing_feedback{1.0, 1.0, 0.0};
  BalanceMode balance_mode = BalanceMode::Lqr;  // balance.mode; --balance overrides it
  BalanceParams balance;            // IMU tilt/rate feedback on the leg goals (core/balance.hpp), gyro modes
  // balance.joint_feedback_everywhere: the fuzzy and lqr modes add that joint feedback too (the
  // supervisor on top of the stabiliser); preview never has it. false: u_s alone, as in the paper.
  bool balance_joint_feedback_everywhere = true;
  StepAdjusterParams step_adjust;   // recovery steps (core/step_adjuster.hpp), modes gyro+step and fuzzy+step
  // Supervisory fuzzy controller (core/fuzzy_supervisor.hpp); its model (T, z_c) follows `period`
  // and `com_height`. Used in balance modes fuzzy (the rule blend) and lqr (its crisp gain).
  FuzzySupervisorParams fuzzy;
  // Servo angles (rad, servo convention, index = ID - 1) held by the arms and head; legs ignored.
  std::array<double, io::kJoints> upper_body_pose_rad{};
  double startup_move_time = 2.0;   // s, glide from where the servos are to the standing pose
  double startup_settle_time = 0.5; // s, hold the standing pose before walking
  double stop_timeout = 5.0;        // s, how long finishing the step and standing may take
  double fall_tilt_rad = 0.7;       // trunk tilt (from the IMU estimate) treated as a fall
  double tilt_filter_time_constant = 0.5;  // s, complementary filter accel/gyro
  FaultParams faults;               // safety.max_consecutive_bus_failures, alarm_* (fault_policy.hpp)
  double max_goal_rate = 20.0;      // rad/s, safety.max_goal_rate: no goal moves faster
  io::StartupChecks startup_checks;  // startup.*: what connect() checks before anything moves
  ButtonParams buttons;

  WalkConfig();
  // `compliance` with the stiffness of each leg joint from its P gain and stall_torque.
  ComplianceParams compliance_params() const;
  // The velocity lead with each leg joint's time constant from its P gain and no_load_speed.
  ServoLagParams servo_lag_params() const;
};

// Loads `path` over the defaults. Returns an empty string on success, else one line saying what is
// wrong: "FILE:LINE:COLUMN: 'key.path': what" (hil/yaml_config.hpp), or "FILE: cannot open file (...)".
// On an error `config` may be partly loaded.
std::string load_walk_config(const std::string& path, WalkConfig& config);
// The same from the text of a file; `name` is the file name the messages use.
std::string parse_walk_config(const std::string& text, const std::string& name, WalkConfig& config);
// Range checks that the pattern generator does not do itself.
std::string validate(const WalkConfig& config);

}  // namespace darwin::controller::app
