#include "darwin/sim/ode/mx28.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::sim::ode {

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
  output_torque_ = 0.0;
  engaged_ = true;
}

double Mx28Servo::quantize(double angle) const {
  if (!p_.quantize_feedback || p_.encoder_counts <= 0) return angle;
  const double step = 2.0 * M_PI / p_.encoder_counts;
  return std::round(angle / step) * step;
}

double Mx28Servo::drive(const ServoCommand& cmd, bool powered, double volts, double angle, double rate, double h) {
  const double b = p_.back_emf_damping();
  const double losses = p_.viscous_friction * rate + friction_torque(rate);
  const bool enabled = powered && cmd.torque_enabled;
  if (!enabled) {
    // Limp: H-bridge off (coast), or shorted as a brake if so configured. The rotor inertia stays
    // geared to the output (armature), and so do the gear losses.
    was_enabled_ = false;
    duty_ = 0.0;
    integral_ = 0.0;
    setpoint_ = angle;
    gear_ = angle;
    engaged_ = true;
    motor_torque_ = p_.back_emf_when_limp ? -b * rate : 0.0;
    output_torque_ = motor_torque_ - losses;
    return output_torque_;
  }
  if (!was_enabled_) {
    // Torque just came on: the profile starts where the horn is.
    setpoint_ = angle;
    integral_ = 0.0;
    was_enabled_ = true;
  }
  // Moving Speed register: the set-point moves towards the goal at that speed (0 = no limit).
  if (cmd.moving_speed_rad_s > 0.0) {
    const double step = cmd.moving_speed_rad_s * h;
    setpoint_ += std::clamp(cmd.goal_position_rad - setpoint_, -step, step);
  } else {
    setpoint_ = cmd.goal_position_rad;
  }
  const double e = setpoint_ - quantize(angle);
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
  duty_ = std::clamp(kp * e + ki * integral_ - kd * rate, -u_max, u_max);
  if (p_.backlash_rad > 0.0) {
    const double g = 0.5 * p_.backlash_rad;
    const double delta = gear_ - angle;
    engaged_ = (duty_ > 0.0 && delta >= g - 1e-12) || (duty_ < 0.0 && delta <= -g + 1e-12);
    if (engaged_) {
      gear_ = angle + std::copysign(g, duty_);
    } else {
      // Gap open: the motor side spins up freely (massless here) and crosses the play at its
      // no-load speed for this duty; the output only feels its bearing friction.
      gear_ = std::clamp(gear_ + duty_ * p_.no_load_speed(volts) * h, angle - g, angle + g);
      motor_torque_ = 0.0;
      output_torque_ = -friction_torque(rate);
      return output_torque_;
    }
  } else {
    gear_ = angle;
  }
  motor_torque_ = p_.stall_torque(volts) * duty_ - b * rate;
  output_torque_ = motor_torque_ - losses;
  return output_torque_;
}

}  // namespace darwin::sim::ode
