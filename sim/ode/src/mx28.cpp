#include "darwin/sim/ode/mx28.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::sim::ode {
namespace {
constexpr double kMotorRowForceCap = 100.0;  // N*m: never reached in normal use, only guards blow-ups

// Coulomb friction as an exact bounded velocity constraint (vel 0, |tau| <= f).
MotorRow friction_row(double f) {
  MotorRow row;
  if (f <= 0.0) return row;
  row.active = true;
  row.target_velocity = 0.0;
  row.cfm = 0.0;
  row.fmax = f;
  return row;
}
}  // namespace

double Mx28Servo::friction_torque(double rate) const {
  const double w = p_.friction_smoothing_rad_s;
  return p_.coulomb_friction * (w > 0.0 ? std::clamp(rate / w, -1.0, 1.0) : (rate > 0 ? 1.0 : rate < 0 ? -1.0 : 0.0));
}

void Mx28Servo::reset(double angle) {
  setpoint_ = angle;
  integral_ = 0.0;
  gear_ = angle;
  duty_ = 0.0;
  motor_torque_ = 0.0;
  engaged_ = true;
}

double Mx28Servo::quantize(double angle) const {
  if (!p_.quantize_feedback || p_.encoder_counts <= 0) return angle;
  const double step = 2.0 * M_PI / p_.encoder_counts;
  return std::round(angle / step) * step;
}

MotorRow Mx28Servo::plan(const ServoCommand& cmd, bool powered, double volts, double angle, double rate,
                         double h) {
  const double b = p_.back_emf_damping();
  const double jh = p_.armature_mode == ArmatureMode::JointRow ? p_.armature / h : 0.0;
  MotorRow row;
  const bool enabled = powered && cmd.torque_enabled;
  if (!enabled) {
    // Limp: H-bridge off. What remains is the rotor inertia (always geared to the output), the gear's
    // viscous loss and, if configured as a short brake, the back-EMF.
    was_enabled_ = false;
    energised_ = false;
    duty_ = 0.0;
    integral_ = 0.0;
    setpoint_ = angle;
    gear_ = angle;
    engaged_ = true;
    const double c = p_.viscous_friction + (p_.back_emf_when_limp ? b : 0.0);
    const double C = c + jh;
    if (C <= 0.0) return friction_row(p_.coulomb_friction);
    row.active = true;
    row.target_velocity = (jh * rate - friction_torque(rate)) / C;
    row.cfm = 1.0 / C;
    row.fmax = kMotorRowForceCap;
    return row;
  }
  if (!was_enabled_) {
    // Torque just came on: the profile starts where the horn is.
    setpoint_ = angle;
    integral_ = 0.0;
    was_enabled_ = true;
  }
  energised_ = true;
  // Moving Speed register: the set-point moves towards the goal at that speed (0 = no limit).
  if (cmd.moving_speed_rad_s > 0.0) {
    const double step = cmd.moving_speed_rad_s * h;
    setpoint_ += std::clamp(cmd.goal_position_rad - setpoint_, -step, step);
  } else {
    setpoint_ = cmd.goal_position_rad;
  }
  const double measured = quantize(angle);
  const double e = setpoint_ - measured;
  const double kp = Mx28Params::kp_duty_per_rad(cmd.p_gain);
  const double ki = Mx28Params::ki_duty_per_rad_s(cmd.i_gain);
  const double kd = Mx28Params::kd_duty_per_rad_per_s(cmd.d_gain);
  if (ki > 0.0) {
    integral_ += e * h;
    const double lim = p_.integral_limit_duty / ki;
    integral_ = std::clamp(integral_, -lim, lim);
  } else {
    integral_ = 0.0;
  }
  const double u_max = p_.max_duty * std::clamp(cmd.torque_limit_fraction, 0.0, 1.0);
  const double ts = p_.stall_torque(volts);
  const double u_pi = kp * e + ki * integral_;
  const double u_cmd = u_pi - kd * rate;
  double c, cv;  // torque = cv - c*w
  if (std::abs(u_cmd) < u_max) {
    duty_ = u_cmd;
    c = b + p_.viscous_friction + ts * kd;
    cv = ts * u_pi;
  } else {
    duty_ = std::copysign(u_max, u_cmd);
    c = b + p_.viscous_friction;
    cv = ts * duty_;
  }
  if (p_.backlash_rad > 0.0) {
    const double g = 0.5 * p_.backlash_rad;
    const double delta = gear_ - angle;
    engaged_ = (duty_ > 0.0 && delta >= g - 1e-12) || (duty_ < 0.0 && delta <= -g + 1e-12);
    if (!engaged_) {
      // Gap open: the motor side spins up freely (massless here) and crosses the play at its
      // no-load speed for this duty; the output only feels its bearing friction.
      gear_ += duty_ * p_.no_load_speed(volts) * h;
      gear_ = std::clamp(gear_, angle - g, angle + g);
      return friction_row(p_.coulomb_friction);
    }
  }
  const double C = c + jh;
  row.active = true;
  row.target_velocity = (cv - friction_torque(rate) + jh * rate) / C;
  row.cfm = 1.0 / C;
  row.fmax = kMotorRowForceCap;
  return row;
}

void Mx28Servo::finish(double volts, double angle, double new_rate) {
  const double b = p_.back_emf_damping();
  if (energised_) {
    motor_torque_ = (p_.backlash_rad > 0.0 && !engaged_) ? 0.0 : p_.stall_torque(volts) * duty_ - b * new_rate;
  } else {
    motor_torque_ = p_.back_emf_when_limp ? -b * new_rate : 0.0;
  }
  if (p_.backlash_rad > 0.0) {
    const double g = 0.5 * p_.backlash_rad;
    if (engaged_ && energised_) gear_ = angle + std::copysign(g, duty_);
    gear_ = std::clamp(gear_, angle - g, angle + g);
  } else {
    gear_ = angle;
  }
}

}  // namespace darwin::sim::ode
