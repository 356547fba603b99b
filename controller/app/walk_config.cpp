#include "walk_config.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>
#include <vector>

#include "darwin/hil/yaml_config.hpp"

namespace darwin::controller::app {

namespace p = darwin::protocols;

WalkConfig::WalkConfig() {
  // Walking defaults for the real servos (the core library keeps its ideal-model defaults): with
  // T_ss 0.25 s / Z_g 0.03 m the swing knee needs ~12 rad/s, twice the MX-28's no-load speed.
  auto& g = generator;
  g.planner.timing.single_support = 0.4;
  g.planner.timing.double_support = 0.1;
  g.swing.lift_height = 0.02;
  g.swing.alpha = 0.5;
  // Slower landings track a little better forward (0.03: 17.8 mm) but a 20 s sideways walk turns by
  // 0.5 rad at 0.03, and at 0.09-0.1 preview-mode feet land 30 ms early (docs/results.md).
  g.swing.landing_speed = 0.125;
  // Kajita's second preview stage over 0.4 s: with the joint feedback everywhere, undisturbed
  // foot-relative tracking 24.1 -> 18.2 mm in lqr mode, 24.9 -> 19.6 in fuzzy (docs/results.md).
  g.zmp_correction = PatternGeneratorParams::ZmpCorrection::Multibody;
  g.multibody_horizon = 0.4;
  // The crisp LQR gain K wherever one axis is in walking's range, 1.5 K when both are outer. The core
  // library's half gain for (zero, zero) tracks worse on the robot (22.2 against 19.6 mm; K
  // everywhere, which is the lqr mode, 18.2; docs/results.md).
  fuzzy.rule_scale = {{{1.5, 1.0, 1.5}, {1.0, 1.0, 1.0}, {1.5, 1.0, 1.5}}};
  g.planner.limits.max_lateral = 0.06;
  leg_p_gain = 64;
  balance.hip_roll = {0.0, 0.1};
  balance.ankle_roll = {0.0, 0.1};
  // 0.05, not the 0.1 of the other rate terms: with the feet landing flat and on time (swing_feedback,
  // landing_speed), 0.1 pushes both feet onto their heels in double support as the trunk pitches back
  // after touch-down (undisturbed 0.1 m/s walk: foot-relative tracking 34.7 mm at 0.1, 24.4 mm at 0.05).
  balance.ankle_pitch = {0.0, 0.05};
  for (int i = 0; i < io::kJoints; ++i) upper_body_pose_rad[i] = p::servo_counts_to_radians(p::kWalkReadyCounts[i]);
}

ComplianceParams WalkConfig::compliance_params() const {
  ComplianceParams c = compliance;
  for (int j = 0; j < kLegJointCount; ++j) c.stiffness[j] = mx28_stiffness(leg_p(j), stall_torque);
  return c;
}

ServoLagParams WalkConfig::servo_lag_params() const {
  ServoLagParams s;
  s.gain = velocity_lead_gain;
  s.max_offset = compliance.max_offset;
  for (int j = 0; j < kLegJointCount; ++j) s.time_constant[j] = leg_p(j) > 0 ? mx28_velocity_lag(leg_p(j), no_load_speed) : 0.0;
  return s;
}

const char* to_string(BalanceMode m) {
  switch (m) {
    case BalanceMode::Preview: return "preview";
    case BalanceMode::Gyro: return "gyro";
    case BalanceMode::Fuzzy: return "fuzzy";
    case BalanceMode::Lqr: return "lqr";
    case BalanceMode::GyroStep: return "gyro+step";
    case BalanceMode::FuzzyStep: return "fuzzy+step";
  }
  return "?";
}

bool parse_balance_mode(const std::string& text, BalanceMode& mode) {
  for (const auto m : {BalanceMode::Preview, BalanceMode::Gyro, BalanceMode::Fuzzy, BalanceMode::Lqr, BalanceMode::GyroStep,
                       BalanceMode::FuzzyStep})
    if (text == to_string(m)) {
      mode = m;
      return true;
    }
  return false;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr BalanceMode kModes[] = {BalanceMode::Preview, BalanceMode::Gyro,     BalanceMode::Fuzzy,
                                  BalanceMode::Lqr,     BalanceMode::GyroStep, BalanceMode::FuzzyStep};

namespace yaml = darwin::hil::yaml;
using yaml::Range;
using Handler = yaml::Reader::Handler;

BalanceMode balance_mode(const yaml::Reader& r, const YAML::Node& v, const std::string& k) {
  return kModes[r.choice(v, k, {to_string(kModes[0]), to_string(kModes[1]), to_string(kModes[2]), to_string(kModes[3]),
                                to_string(kModes[4]), to_string(kModes[5])})];
}

// Reads `root` (a whole file) over `c`; throws yaml::Error.
void read(const yaml::Reader& r, const YAML::Node& root, WalkConfig& c) {
  auto& g = c.generator;
  auto num = [&r](double& dst, Range range = {}) -> Handler {
    return [&r, &dst, range](const YAML::Node& n, const std::string& k) { dst = r.number(n, k, range); };
  };
  auto deg = [&r](double& dst, Range range = {}) -> Handler {
    return [&r, &dst, range](const YAML::Node& n, const std::string& k) { dst = r.number(n, k, range) * kDeg; };
  };
  // MX-28 gains are whole numbers 0..254.
  auto gain = [&r](const YAML::Node& n, const std::string& k) { return static_cast<std::uint8_t>(r.integer(n, k, 0, 254)); };
  auto u8 = [&gain](std::uint8_t& dst) -> Handler {
    return [&gain, &dst](const YAML::Node& n, const std::string& k) { dst = gain(n, k); };
  };
  auto flag = [&r](bool& dst) -> Handler {
    return [&r, &dst](const YAML::Node& n, const std::string& k) { dst = r.boolean(n, k); };
  };
  r.section(root, "", {
    {"period", num(g.preview.model.period, Range::above_up_to(0.0, 0.1))},
    {"com_height", num(g.preview.model.com_height, Range::above(0.0))},
    {"preview", [&](const YAML::Node& n, const std::string& k) {
       r.section(n, k, {{"horizon", num(g.preview.horizon)}, {"q", num(g.preview.q_error)}, {"r", num(g.preview.r_input)}});
     }},
    {"step", [&](const YAML::Node& n, const std::string& k) {
       auto& pl = g.planner;
       r.section(n, k, {{"single_support", num(pl.timing.single_support)},
                        {"double_support", num(pl.timing.double_support)},
                        {"height", num(g.swing.lift_height)},
                        {"swing_alpha", num(g.swing.alpha)},
                        {"landing_speed", num(g.swing.landing_speed)},
                        {"half_separation", num(pl.half_separation)},
                        {"initial_shift", num(pl.initial_shift_duration)},
                        {"final_shift", num(pl.final_shift_duration)},
                        {"max_forward", num(pl.limits.max_forward)},
                        {"max_backward", num(pl.limits.max_backward)},
                        {"max_lateral", num(pl.limits.max_lateral)},
                        {"max_turn_deg", deg(pl.limits.max_turn)}});
     }},
    {"zmp", [&](const YAML::Node& n, const std::string& k) {
       r.section(n, k, {{"delta", num(g.zmp.inward_shift)},
                        {"transition", [&](const YAML::Node& v, const std::string& kk) {
                           g.zmp.transition = r.choice(v, kk, {"linear", "smooth"}) == 0 ? ZmpTransition::Linear : ZmpTransition::Smooth;
                         }},
                        {"correction", [&](const YAML::Node& v, const std::string& kk) {
                           g.zmp_correction = r.choice(v, kk, {"none", "multibody"}) == 0 ? PatternGeneratorParams::ZmpCorrection::None
                                                                                        : PatternGeneratorParams::ZmpCorrection::Multibody;
                         }},
                        {"multibody_horizon", num(g.multibody_horizon, Range::above(0.0))}});
     }},
    {"body", [&](const YAML::Node& n, const std::string& k) {
       r.section(n, k, {{"com_offset", [&](const YAML::Node& v, const std::string& kk) {
                           const auto a = r.numbers<3>(v, kk, {}, "3 numbers [x, y, z] (m)");
                           for (int i = 0; i < 3; ++i) g.com_offset[i] = a[i];
                         }},
                        {"com_model", [&](const YAML::Node& v, const std::string& kk) {
                           g.com_model = r.choice(v, kk, {"lumped", "links"}) == 0 ? PatternGeneratorParams::ComModel::Lumped
                                                                                  : PatternGeneratorParams::ComModel::Links;
                         }},
                        {"torso_pitch_deg", deg(g.torso_pitch)},
                        {"reach_margin", num(g.reach_margin)}});
     }},
    {"gains", [&](const YAML::Node& n, const std::string& k) {
       r.section(n, k, {{"leg_p", [&](const YAML::Node& v, const std::string& kk) {
                           if (v.IsSequence()) {
                             r.require_sequence(v, kk, "6 gains [hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll] (or one gain)", 6);
                             for (std::size_t i = 0; i < 6; ++i) c.leg_p_joint[i] = gain(v[i], yaml::Reader::index(kk, i));
                             c.leg_p_gain = c.leg_p_joint[2];
                           } else {
                             c.leg_p_gain = gain(v, kk);
                             c.leg_p_joint = {};
                           }
                         }}, {"leg_i", u8(c.leg_i_gain)}, {"leg_d", u8(c.leg_d_gain)},
                        {"arm_p", u8(c.arm_p_gain)}, {"head_p", u8(c.head_p_gain)}});
     }},
    {"compliance", [&](const YAML::Node& n, const std::string& k) {
       auto& cc = c.compliance;
       r.section(n, k, {{"gain", num(cc.gain)},
                        {"stall_torque", num(c.stall_torque, Range::above(0.0))},
                        {"total_mass", num(cc.total_mass)},
                        {"leg_mass", [&](const YAML::Node& v, const std::string& kk) {
                           const auto a = r.numbers<4>(v, kk, {}, "4 masses [hip, thigh, shank, ankle_foot] (kg)");
                           for (int i = 0; i < 4; ++i) cc.leg_mass[i] = a[i];
                         }},
                        {"max_offset_deg", deg(cc.max_offset)},
                        {"velocity_gain", num(c.velocity_lead_gain)},
                        {"no_load_speed", num(c.no_load_speed, Range::above(0.0))}});
     }},
    {"swing_feedback", [&](const YAML::Node& n, const std::string& k) {
       r.section(n, k, {{"placement", num(c.swing_feedback.placement)}, {"leveling", num(c.swing_feedback.leveling)},
                        {"tilt", num(c.swing_feedback.tilt)}});
     }},
    {"balance", [&](const YAML::Node& n, const std::string& k) {
       auto& b = c.balance;
       auto pair = [&r](BalanceGains& dst) -> Handler {
         return [&r, &dst](const YAML::Node& v, const std::string& kk) {
           const auto a = r.numbers<2>(v, kk, {}, "2 gains [angle_gain, rate_gain]");
           dst.angle = a[0], dst.rate = a[1];
         };
       };
       r.section(n, k, {{"mode", [&](const YAML::Node& v, const std::string& kk) { c.balance_mode = balance_mode(r, v, kk); }},
                        {"hip_roll", pair(b.hip_roll)}, {"ankle_roll", pair(b.ankle_roll)},
                        {"hip_pitch", pair(b.hip_pitch)}, {"knee", pair(b.knee)},
                        {"ankle_pitch", pair(b.ankle_pitch)},
                        {"swing_hip_roll", pair(b.swing_hip_roll)},
                        {"max_offset_deg", deg(b.max_offset)},
                        {"stance_only", flag(b.stance_only)},
                        {"joint_feedback_everywhere", flag(c.balance_joint_feedback_everywhere)}});
     }},
    {"fuzzy", [&](const YAML::Node& n, const std::string& k) {
       auto& f = c.fuzzy;
       auto triple = [&r](std::array<double, 3>& dst, Range range, const char* what) -> Handler {
         return [&r, &dst, range, what](const YAML::Node& v, const std::string& kk) { dst = r.numbers<3>(v, kk, range, what); };
       };
       auto axis = [&](FuzzyMemberships& m) -> Handler {
         return [&](const YAML::Node& v, const std::string& kk) {
           r.section(v, kk, {{"centre", triple(m.centre, Range::any(), "3 centres [negative, zero, positive] (m/s^2)")},
                             {"sigma", triple(m.sigma, Range::above(0.0), "3 widths [negative, zero, positive] (m/s^2)")}});
           if (!(m.centre[0] < m.centre[1] && m.centre[1] < m.centre[2]))
             r.fail(v["centre"] ? v["centre"] : v, kk + ".centre", "must be strictly increasing (negative < zero < positive)");
         };
       };
       r.section(n, k, {{"x", axis(f.x)}, {"y", axis(f.y)},
                        {"rule_scale", [&](const YAML::Node& v, const std::string& kk) {
                           r.require_sequence(v, kk, "3 rows (a_x negative, zero, positive) of 3 scales (a_y)", 3);
                           for (std::size_t i = 0; i < 3; ++i)
                             f.rule_scale[i] = r.numbers<3>(v[i], yaml::Reader::index(kk, i), Range::at_least(0.0),
                                                            "3 scales (a_y negative, zero, positive)");
                         }},
                        {"q", [&](const YAML::Node& v, const std::string& kk) {
                           f.q = r.numbers<3>(v, kk, Range::at_least(0.0), "3 weights [position, velocity, acceleration]");
                           if (!(f.q[0] > 0)) r.fail(v[0], yaml::Reader::index(kk, 0), "the position error weight must be > 0");
                         }},
                        {"r", num(f.r, Range::above(0.0))}});
     }},
    {"upper_body_deg", [&](const YAML::Node& n, const std::string& k) {
       // Arms (IDs 1..6) and head (19, 20): servo angles in degrees.
       std::vector<std::pair<std::string, Handler>> joints;
       for (int i = 0; i < io::kJoints; ++i)
         if (i < 6 || i >= 18) joints.emplace_back(std::string(p::kJointNames[i]), deg(c.upper_body_pose_rad[i]));
       r.section(n, k, joints);
     }},
    {"fsr", [&](const YAML::Node& n, const std::string& k) {
       auto cells = [&r](std::array<std::array<double, 2>, 4>& dst) -> Handler {
         return [&r, &dst](const YAML::Node& v, const std::string& kk) {
           r.require_sequence(v, kk, "four [x, y] cell positions (FSR1..FSR4)", 4);
           for (std::size_t i = 0; i < 4; ++i) dst[i] = r.numbers<2>(v[i], yaml::Reader::index(kk, i), {}, "[x, y] in metres");
         };
       };
       r.section(n, k, {{"cells_left_m", cells(c.fsr.left_cells)}, {"cells_right_m", cells(c.fsr.right_cells)},
                        {"min_total_newton", num(c.fsr.min_total_newton)}});
     }},
    {"imu", [&](const YAML::Node& n, const std::string& k) {
       // Three numbers (CM730 channels X, Y, Z) in `range`.
       auto counts3 = [&r](std::array<double, 3>& dst, Range range) -> Handler {
         return [&r, &dst, range](const YAML::Node& v, const std::string& kk) { dst = r.numbers<3>(v, kk, range, "[x, y, z] (counts)"); };
       };
       r.section(n, k, {{"gyro_zero_counts", counts3(c.imu.gyro_zero, Range::closed(0, 1023))},
                        {"accel_zero_counts", counts3(c.imu.accel_zero, Range::closed(0, 1023))},
                        {"accel_counts_per_g", counts3(c.imu.accel_counts_per_g, Range::closed(1, 1023))},
                        {"gyro_dps_per_count", num(c.imu.gyro.dps_per_count, Range::above(0.0))},
                        {"accel_z_sign", [&](const YAML::Node& v, const std::string& kk) {
                           const double s = r.number(v, kk);
                           if (s != 1 && s != -1) r.fail(v, kk, "must be +1 or -1, got " + yaml::format_number(s));
                           c.imu.accel_z_sign = static_cast<int>(s);
                         }}});
     }},
    {"startup", [&](const YAML::Node& n, const std::string& k) {
       auto& sc = c.startup_checks;
       auto whole = [&r](auto& dst, long long lo, long long hi) -> Handler {
         return [&r, &dst, lo, hi](const YAML::Node& v, const std::string& kk) {
           dst = static_cast<std::remove_reference_t<decltype(dst)>>(r.integer(v, kk, lo, hi));
         };
       };
       r.section(n, k, {{"move_time", num(c.startup_move_time, Range::at_least(0.0))},
                        {"settle_time", num(c.startup_settle_time, Range::at_least(0.0))},
                        {"checks", flag(sc.enabled)},
                        {"min_voltage_v", num(sc.min_voltage_v, Range{0.0, 25.0, false, true})},
                        {"cm730_model", whole(sc.cm730_model, 0, 65535)},
                        {"servo_model", whole(sc.servo_model, 0, 65535)},
                        {"min_servo_firmware", whole(sc.min_servo_firmware, 0, 255)}});
     }},
    {"step_adjust", [&](const YAML::Node& n, const std::string& k) {
       auto& sa = c.step_adjust;
       const Range metres = Range::closed(0.0, 0.08);
       r.section(n, k, {{"trigger", num(sa.trigger, Range::above(0.0))}, {"gain", num(sa.gain, Range::at_least(0.0))},
                        {"high_pass_time", num(sa.high_pass_time, Range::above(0.0))},
                        {"max_forward", num(sa.max_forward, metres)}, {"max_backward", num(sa.max_backward, metres)},
                        {"max_outward", num(sa.max_outward, metres)},
                        {"max_inward", num(sa.max_inward, Range::closed(0.0, 0.02))},
                        {"max_rate", num(sa.max_rate, Range::above(0.0))},
                        {"min_time_to_touchdown", num(sa.min_time_to_touchdown, Range::at_least(0.0))},
                        {"max_hasten", num(sa.max_hasten, Range::closed(0.0, 0.3))},
                        {"hasten_rate", num(sa.hasten_rate, Range::above_up_to(0.0, 5.0))},
                        {"hasten_trigger", num(sa.hasten_trigger, Range::closed(0.0, 0.1))},
                        {"min_single_support", num(sa.min_single_support, Range::above_up_to(0.0, 2.0))},
                        {"step_out", flag(sa.step_out)},
                        {"step_out_shift", num(sa.step_out_shift, Range::above_up_to(0.0, 1.0))},
                        {"standing_max_forward", num(sa.standing_max_forward, metres)},
                        {"standing_max_backward", num(sa.standing_max_backward, metres)},
                        {"step_out_sideways", flag(sa.step_out_sideways)},
                        {"step_out_rearm", num(sa.step_out_rearm, Range::closed(0.0, 10.0))},
                        {"recovery_hold", num(sa.recovery_hold, Range::closed(0.0, 10.0))},
                        {"supervisor_share", num(sa.supervisor_share, Range::closed(0.0, 1.0))}});
     }},
    {"buttons", [&](const YAML::Node& n, const std::string& k) {
       auto bit = [&r](int& dst) -> Handler {
         return [&r, &dst](const YAML::Node& v, const std::string& kk) { dst = static_cast<int>(r.integer(v, kk, 0, 7)); };
       };
       r.section(n, k, {{"mode_bit", bit(c.buttons.mode_bit)}, {"start_bit", bit(c.buttons.start_bit)},
                        {"modes", [&](const YAML::Node& v, const std::string& kk) {
                           if (!v.IsSequence() || v.size() == 0) r.fail(v, kk, "expected a non-empty list of balance modes");
                           c.buttons.modes.clear();
                           for (std::size_t i = 0; i < v.size(); ++i)
                             c.buttons.modes.push_back(balance_mode(r, v[i], yaml::Reader::index(kk, i)));
                         }}});
     }},
    {"safety", [&](const YAML::Node& n, const std::string& k) {
       r.section(n, k, {{"fall_tilt_deg", deg(c.fall_tilt_rad, Range::above(0.0))},
                        {"stop_timeout", num(c.stop_timeout, Range::above(0.0))},
                        {"tilt_filter_time_constant", num(c.tilt_filter_time_constant, Range::above(0.0))},
                        {"max_consecutive_bus_failures", [&](const YAML::Node& v, const std::string& kk) {
                           c.faults.bus_failures = static_cast<int>(r.integer(v, kk, 1, std::numeric_limits<int>::max()));
                         }},
                        {"alarm_torque_limit", num(c.faults.alarm_torque_limit)},
                        {"alarm_gain_scale", num(c.faults.alarm_gain_scale)},
                        {"max_goal_rate", num(c.max_goal_rate, Range::above(0.0))}});
     }},
  });
  c.fuzzy.model = g.preview.model;
}

}  // namespace

std::string parse_walk_config(const std::string& text, const std::string& name, WalkConfig& config) {
  const yaml::Reader r(name);
  try {
    const YAML::Node root = yaml::parse(text, name);
    if (!root.IsNull()) read(r, root, config);  // an empty file changes nothing
  } catch (const yaml::Error& e) {
    return e.what();
  } catch (const YAML::Exception& e) {
    return r.convert(e).what();
  }
  return {};
}

std::string load_walk_config(const std::string& path, WalkConfig& config) {
  std::string text;
  try {
    text = yaml::read_file(path);
  } catch (const yaml::Error& e) {
    return e.what();
  }
  return parse_walk_config(text, path, config);
}

std::string validate(const WalkConfig& c) {
  const auto& m = c.generator.preview.model;
  if (!(m.com_height > 0)) return "com_height must be positive (got " + std::to_string(m.com_height) + " m)";
  if (!(m.period > 0) || m.period > 0.1) return "period must be in (0, 0.1] s (got " + std::to_string(m.period) + ")";
  if (c.startup_move_time < 0 || c.startup_settle_time < 0) return "startup times must not be negative";
  if (!(c.stop_timeout > 0)) return "safety.stop_timeout must be positive";
  if (!(c.fall_tilt_rad > 0)) return "safety.fall_tilt_deg must be positive";
  if (!(c.tilt_filter_time_constant > 0)) return "safety.tilt_filter_time_constant must be positive";
  if (!(c.stall_torque > 0)) return "compliance.stall_torque must be positive";
  for (int j = 0; j < kLegJointCount; ++j)
    if (c.leg_p(j) == 0) return "gains.leg_p must be > 0 (the legs would be limp)";
  if (auto e = darwin::controller::validate(c.compliance_params()); !e.empty()) return e;
  if (!(c.no_load_speed > 0)) return "compliance.no_load_speed must be positive";
  if (auto e = darwin::controller::validate(c.servo_lag_params()); !e.empty()) return "compliance (velocity_gain, no_load_speed): " + e;
  if (auto e = darwin::controller::validate(c.swing_feedback); !e.empty()) return "swing_feedback: " + e;
  if (auto e = darwin::controller::validate(c.balance); !e.empty()) return e;
  if (auto e = darwin::controller::validate(c.fuzzy); !e.empty()) return e;
  if (c.imu.gyro.dps_per_count <= 0) return "imu.gyro_dps_per_count must be positive";
  if (!(c.startup_checks.min_voltage_v >= 0 && c.startup_checks.min_voltage_v < 25))
    return "startup.min_voltage_v must be in [0, 25) V";
  if (c.buttons.mode_bit == c.buttons.start_bit) return "buttons.mode_bit and buttons.start_bit must differ";
  if (c.buttons.modes.empty()) return "buttons.modes must not be empty";
  if (auto e = validate(c.faults); !e.empty()) return e;
  {
    StepAdjusterParams sa = c.step_adjust;
    sa.period = m.period;
    if (auto e = darwin::controller::validate(sa); !e.empty()) return e;
  }
  if (!(c.max_goal_rate > 0)) return "safety.max_goal_rate must be positive (rad/s)";
  return {};
}

}  // namespace darwin::controller::app
