#include "walk_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <type_traits>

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
  g.swing.landing_speed = 0.125;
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
  }
  return "?";
}

bool parse_balance_mode(const std::string& text, BalanceMode& mode) {
  for (const auto m : {BalanceMode::Preview, BalanceMode::Gyro, BalanceMode::Fuzzy, BalanceMode::Lqr})
    if (text == to_string(m)) {
      mode = m;
      return true;
    }
  return false;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct ConfigError {
  std::string message;
};

std::string where(const YAML::Node& n) {
  return n.Mark().line >= 0 ? " (line " + std::to_string(n.Mark().line + 1) + ")" : "";
}

double number(const YAML::Node& n, const std::string& key) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw ConfigError{key + ": must be a finite number" + where(n)};
    return v;
  } catch (const YAML::Exception&) {
    throw ConfigError{key + ": expected a number, got '" + n.Scalar() + "'" + where(n)};
  }
}

std::uint8_t gain(const YAML::Node& n, const std::string& key) {
  const double v = number(n, key);
  if (v < 0 || v > 254 || v != std::floor(v)) throw ConfigError{key + ": MX-28 gains are integers 0..254" + where(n)};
  return static_cast<std::uint8_t>(v);
}

// Reads a mapping whose keys must all be known.
void section(const YAML::Node& node, const std::string& name,
             const std::map<std::string, std::function<void(const YAML::Node&, const std::string&)>>& keys) {
  if (!node) return;
  if (!node.IsMap()) throw ConfigError{name + ": expected a mapping" + where(node)};
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    const auto full = name.empty() ? key : name + "." + key;
    const auto it = keys.find(key);
    if (it == keys.end()) throw ConfigError{"unknown key '" + full + "'" + where(kv.first)};
    it->second(kv.second, full);
  }
}

}  // namespace

std::string load_walk_config(const std::string& path, WalkConfig& c) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return "cannot read config file '" + path + "'";
  } catch (const YAML::Exception& e) {
    return path + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg;
  }
  if (root.IsNull()) return {};
  auto& g = c.generator;
  auto num = [](double& dst) { return [&dst](const YAML::Node& n, const std::string& k) { dst = number(n, k); }; };
  auto deg = [](double& dst) { return [&dst](const YAML::Node& n, const std::string& k) { dst = number(n, k) * kDeg; }; };
  auto u8 = [](std::uint8_t& dst) { return [&dst](const YAML::Node& n, const std::string& k) { dst = gain(n, k); }; };
  try {
    section(root, "", {
      {"period", num(g.preview.model.period)},
      {"com_height", num(g.preview.model.com_height)},
      {"preview", [&](const YAML::Node& n, const std::string& k) {
         section(n, k, {{"horizon", num(g.preview.horizon)}, {"q", num(g.preview.q_error)}, {"r", num(g.preview.r_input)}});
       }},
      {"step", [&](const YAML::Node& n, const std::string& k) {
         auto& pl = g.planner;
         section(n, k, {{"single_support", num(pl.timing.single_support)},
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
         section(n, k, {{"delta", num(g.zmp.inward_shift)},
                        {"transition", [&](const YAML::Node& v, const std::string& kk) {
                           const auto s = v.as<std::string>();
                           if (s == "linear") g.zmp.transition = ZmpTransition::Linear;
                           else if (s == "smooth") g.zmp.transition = ZmpTransition::Smooth;
                           else throw ConfigError{kk + ": 'linear' or 'smooth', got '" + s + "'" + where(v)};
                         }}});
       }},
      {"body", [&](const YAML::Node& n, const std::string& k) {
         section(n, k, {{"com_offset", [&](const YAML::Node& v, const std::string& kk) {
                           if (!v.IsSequence() || v.size() != 3) throw ConfigError{kk + ": expected [x, y, z]" + where(v)};
                           for (int i = 0; i < 3; ++i) g.com_offset[i] = number(v[i], kk);
                         }},
                        {"torso_pitch_deg", deg(g.torso_pitch)},
                        {"reach_margin", num(g.reach_margin)}});
       }},
      {"gains", [&](const YAML::Node& n, const std::string& k) {
         section(n, k, {{"leg_p", [&](const YAML::Node& v, const std::string& kk) {
                           if (v.IsSequence()) {
                             if (v.size() != 6) throw ConfigError{kk + ": a gain or [hip_yaw, hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll]" + where(v)};
                             for (int i = 0; i < 6; ++i) c.leg_p_joint[i] = gain(v[i], kk);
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
         section(n, k, {{"gain", num(cc.gain)},
                        {"stall_torque", num(c.stall_torque)},
                        {"total_mass", num(cc.total_mass)},
                        {"leg_mass", [&](const YAML::Node& v, const std::string& kk) {
                           if (!v.IsSequence() || v.size() != 4) throw ConfigError{kk + ": expected [hip, thigh, shank, ankle_foot] (kg)" + where(v)};
                           for (int i = 0; i < 4; ++i) cc.leg_mass[i] = number(v[i], kk);
                         }},
                        {"max_offset_deg", deg(cc.max_offset)},
                        {"velocity_gain", num(c.velocity_lead_gain)},
                        {"no_load_speed", num(c.no_load_speed)}});
       }},
      {"swing_feedback", [&](const YAML::Node& n, const std::string& k) {
         section(n, k, {{"placement", num(c.swing_feedback.placement)}, {"leveling", num(c.swing_feedback.leveling)}});
       }},
      {"balance", [&](const YAML::Node& n, const std::string& k) {
         auto& b = c.balance;
         auto pair = [](BalanceGains& dst) {
           return [&dst](const YAML::Node& v, const std::string& kk) {
             if (!v.IsSequence() || v.size() != 2) throw ConfigError{kk + ": expected [angle_gain, rate_gain]" + where(v)};
             dst.angle = number(v[0], kk), dst.rate = number(v[1], kk);
           };
         };
         section(n, k, {{"mode", [&](const YAML::Node& v, const std::string& kk) {
                           const auto s = v.IsScalar() ? v.Scalar() : std::string();
                           if (!parse_balance_mode(s, c.balance_mode))
                             throw ConfigError{kk + ": preview, gyro, fuzzy or lqr, got '" + s + "'" + where(v)};
                         }},
                        {"hip_roll", pair(b.hip_roll)}, {"ankle_roll", pair(b.ankle_roll)},
                        {"hip_pitch", pair(b.hip_pitch)}, {"knee", pair(b.knee)},
                        {"ankle_pitch", pair(b.ankle_pitch)},
                        {"swing_hip_roll", pair(b.swing_hip_roll)},
                        {"max_offset_deg", deg(b.max_offset)},
                        {"stance_only", [&](const YAML::Node& v, const std::string& kk) {
                           try { b.stance_only = v.as<bool>(); } catch (const YAML::Exception&) {
                             throw ConfigError{kk + ": true or false" + where(v)};
                           }
                         }}});
       }},
      {"fuzzy", [&](const YAML::Node& n, const std::string& k) {
         auto& f = c.fuzzy;
         // Three numbers, each checked against `lo` (strict: > lo, else >= lo).
         auto triple = [](std::array<double, 3>& dst, double lo, bool strict, const char* what) {
           return [&dst, lo, strict, what](const YAML::Node& v, const std::string& kk) {
             if (!v.IsSequence() || v.size() != 3) throw ConfigError{kk + ": expected " + what + where(v)};
             for (std::size_t i = 0; i < 3; ++i) {
               const double x = number(v[i], kk);
               if (strict ? !(x > lo) : !(x >= lo))
                 throw ConfigError{kk + "[" + std::to_string(i) + "]: must be " + (strict ? "> " : ">= ") + std::to_string(lo) + where(v[i])};
               dst[i] = x;
             }
           };
         };
         auto axis = [&](FuzzyMemberships& m) {
           return [&m, &triple](const YAML::Node& v, const std::string& kk) {
             section(v, kk, {{"centre", triple(m.centre, -INFINITY, true, "[negative, zero, positive] (m/s^2)")},
                             {"sigma", triple(m.sigma, 0.0, true, "[negative, zero, positive] (m/s^2)")}});
             if (!(m.centre[0] < m.centre[1] && m.centre[1] < m.centre[2]))
               throw ConfigError{kk + ".centre: must be strictly increasing (negative < zero < positive)" + where(v)};
           };
         };
         section(n, k, {{"x", axis(f.x)}, {"y", axis(f.y)},
                        {"rule_scale", [&](const YAML::Node& v, const std::string& kk) {
                           if (!v.IsSequence() || v.size() != 3) throw ConfigError{kk + ": expected 3 rows (a_x negative, zero, positive) of 3 scales (a_y)" + where(v)};
                           for (std::size_t i = 0; i < 3; ++i) triple(f.rule_scale[i], 0.0, false, "3 scales (a_y negative, zero, positive)")(v[i], kk + "[" + std::to_string(i) + "]");
                         }},
                        {"q", triple(f.q, 0.0, false, "[position, velocity, acceleration] weights")},
                        {"r", [&](const YAML::Node& v, const std::string& kk) {
                           f.r = number(v, kk);
                           if (!(f.r > 0)) throw ConfigError{kk + ": must be > 0" + where(v)};
                         }}});
         if (!(f.q[0] > 0)) throw ConfigError{k + ".q[0]: the position error weight must be > 0" + where(n)};
       }},
      {"upper_body_deg", [&](const YAML::Node& n, const std::string& k) {
         if (!n.IsMap()) throw ConfigError{k + ": expected a mapping of joint name to degrees" + where(n)};
         for (const auto& kv : n) {
           const auto name = kv.first.as<std::string>();
           int index = -1;
           for (int i = 0; i < io::kJoints; ++i)
             if (p::kJointNames[i] == name) index = i;
           const bool upper = index >= 0 && (index < 6 || index >= 18);
           if (!upper) throw ConfigError{k + ": '" + name + "' is not an arm or head joint (R_SHOULDER_PITCH .. L_ELBOW, HEAD_PAN, HEAD_TILT)" + where(kv.first)};
           c.upper_body_pose_rad[index] = number(kv.second, k + "." + name) * kDeg;
         }
       }},
      {"fsr", [&](const YAML::Node& n, const std::string& k) {
         auto cells = [](std::array<std::array<double, 2>, 4>& dst) {
           return [&dst](const YAML::Node& v, const std::string& kk) {
             if (!v.IsSequence() || v.size() != 4) throw ConfigError{kk + ": expected four [x, y] cell positions (FSR1..FSR4)" + where(v)};
             for (std::size_t i = 0; i < 4; ++i) {
               if (!v[i].IsSequence() || v[i].size() != 2) throw ConfigError{kk + ": each cell is [x, y] in metres" + where(v[i])};
               for (std::size_t j = 0; j < 2; ++j) dst[i][j] = number(v[i][j], kk);
             }
           };
         };
         section(n, k, {{"cells_left_m", cells(c.fsr.left_cells)}, {"cells_right_m", cells(c.fsr.right_cells)},
                        {"min_total_newton", num(c.fsr.min_total_newton)}});
       }},
      {"imu", [&](const YAML::Node& n, const std::string& k) {
         // Three numbers (CM730 channels X, Y, Z) in [lo, hi].
         auto counts3 = [](std::array<double, 3>& dst, double lo, double hi) {
           return [&dst, lo, hi](const YAML::Node& v, const std::string& kk) {
             if (!v.IsSequence() || v.size() != 3) throw ConfigError{kk + ": expected [x, y, z] (counts)" + where(v)};
             for (std::size_t i = 0; i < 3; ++i) {
               const double x = number(v[i], kk);
               if (!(x >= lo && x <= hi))
                 throw ConfigError{kk + "[" + std::to_string(i) + "]: must be in [" + std::to_string(static_cast<int>(lo)) + ", " +
                                   std::to_string(static_cast<int>(hi)) + "]" + where(v[i])};
               dst[i] = x;
             }
           };
         };
         section(n, k, {{"gyro_zero_counts", counts3(c.imu.gyro_zero, 0, 1023)},
                        {"accel_zero_counts", counts3(c.imu.accel_zero, 0, 1023)},
                        {"accel_counts_per_g", counts3(c.imu.accel_counts_per_g, 1, 1023)},
                        {"gyro_dps_per_count", num(c.imu.gyro.dps_per_count)},
                        {"accel_z_sign", [&](const YAML::Node& v, const std::string& kk) {
                           const double s = number(v, kk);
                           if (s != 1 && s != -1) throw ConfigError{kk + ": +1 or -1" + where(v)};
                           c.imu.accel_z_sign = static_cast<int>(s);
                         }}});
       }},
      {"startup", [&](const YAML::Node& n, const std::string& k) {
         auto& sc = c.startup_checks;
         // A whole number in [lo, hi].
         auto whole = [](auto& dst, double lo, double hi) {
           return [&dst, lo, hi](const YAML::Node& v, const std::string& kk) {
             const double x = number(v, kk);
             if (x < lo || x > hi || x != std::floor(x))
               throw ConfigError{kk + ": a whole number in [" + std::to_string(static_cast<long>(lo)) + ", " +
                                 std::to_string(static_cast<long>(hi)) + "]" + where(v)};
             dst = static_cast<std::remove_reference_t<decltype(dst)>>(x);
           };
         };
         section(n, k, {{"move_time", num(c.startup_move_time)}, {"settle_time", num(c.startup_settle_time)},
                        {"checks", [&](const YAML::Node& v, const std::string& kk) {
                           try { sc.enabled = v.as<bool>(); } catch (const YAML::Exception&) {
                             throw ConfigError{kk + ": true or false" + where(v)};
                           }
                         }},
                        {"min_voltage_v", num(sc.min_voltage_v)},
                        {"cm730_model", whole(sc.cm730_model, 0, 65535)},
                        {"servo_model", whole(sc.servo_model, 0, 65535)},
                        {"min_servo_firmware", whole(sc.min_servo_firmware, 0, 255)}});
       }},
      {"buttons", [&](const YAML::Node& n, const std::string& k) {
         auto bit = [](int& dst) {
           return [&dst](const YAML::Node& v, const std::string& kk) {
             const double x = number(v, kk);
             if (x < 0 || x > 7 || x != std::floor(x)) throw ConfigError{kk + ": a bit number 0..7" + where(v)};
             dst = static_cast<int>(x);
           };
         };
         section(n, k, {{"mode_bit", bit(c.buttons.mode_bit)}, {"start_bit", bit(c.buttons.start_bit)},
                        {"modes", [&](const YAML::Node& v, const std::string& kk) {
                           if (!v.IsSequence() || v.size() == 0)
                             throw ConfigError{kk + ": a non-empty list of balance modes" + where(v)};
                           c.buttons.modes.clear();
                           for (const auto& m : v) {
                             BalanceMode mode{};
                             const auto s = m.IsScalar() ? m.Scalar() : std::string();
                             if (!parse_balance_mode(s, mode))
                               throw ConfigError{kk + ": preview, gyro, fuzzy or lqr, got '" + s + "'" + where(m)};
                             c.buttons.modes.push_back(mode);
                           }
                         }}});
       }},
      {"safety", [&](const YAML::Node& n, const std::string& k) {
         section(n, k, {{"fall_tilt_deg", deg(c.fall_tilt_rad)},
                        {"stop_timeout", num(c.stop_timeout)},
                        {"tilt_filter_time_constant", num(c.tilt_filter_time_constant)},
                        {"max_consecutive_bus_failures", [&](const YAML::Node& v, const std::string& kk) {
                           const double x = number(v, kk);
                           if (x < 1 || x != std::floor(x)) throw ConfigError{kk + ": a whole number >= 1" + where(v)};
                           c.faults.bus_failures = static_cast<int>(x);
                         }},
                        {"alarm_torque_limit", num(c.faults.alarm_torque_limit)},
                        {"alarm_gain_scale", num(c.faults.alarm_gain_scale)},
                        {"max_goal_rate", num(c.max_goal_rate)}});
       }},
    });
    c.fuzzy.model = g.preview.model;
  } catch (const ConfigError& e) {
    return path + ": " + e.message;
  } catch (const YAML::Exception& e) {
    return path + ": " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")";
  }
  return {};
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
  if (!(c.max_goal_rate > 0)) return "safety.max_goal_rate must be positive (rad/s)";
  return {};
}

}  // namespace darwin::controller::app
