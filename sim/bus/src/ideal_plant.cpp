#include "darwin/sim/bus/ideal_plant.hpp"

#include <algorithm>
#include <cmath>

#include "darwin/protocols/units.hpp"

namespace darwin::sim {

namespace p = darwin::protocols;

IdealPlant::IdealPlant(const IdealPlantConfig& config) : config_(config) {
  for (int i = 0; i < kServoCount; ++i) {
    position_[i] = p::servo_counts_to_radians(config_.initial_counts[i]);
    temperature_[i] = config_.servo_temperature_c;
    commands_[i].goal_position_rad = position_[i];
  }
}

void IdealPlant::set_servo_command(int index, const ServoCommand& command) { commands_.at(index) = command; }

void IdealPlant::advance(double dt_s) {
  if (dt_s <= 0) return;
  time_s_ += dt_s;
  for (int i = 0; i < kServoCount; ++i) {
    const ServoCommand& c = commands_[i];
    if (!power_ || !c.torque_enabled || c.torque_limit_fraction <= 0.0) {
      velocity_[i] = 0.0;  // limp: stays put (no gravity in this plant)
      continue;
    }
    double vmax = config_.no_load_speed_rad_s;
    if (c.moving_speed_rad_s > 0.0) vmax = std::min(vmax, c.moving_speed_rad_s);
    const double error = c.goal_position_rad - position_[i];
    const double reach = vmax * dt_s;
    if (std::abs(error) <= reach) {
      position_[i] = c.goal_position_rad;  // arrived within this step: at rest at its end
      velocity_[i] = 0.0;
    } else {
      position_[i] += error > 0 ? reach : -reach;
      velocity_[i] = error > 0 ? vmax : -vmax;
    }
  }
}

ServoState IdealPlant::servo_state(int index) const {
  ServoState s;
  s.position_rad = position_.at(index);
  s.velocity_rad_s = velocity_.at(index);
  s.load_fraction = 0.0;
  s.voltage_v = config_.supply_voltage_v;
  s.temperature_c = temperature_.at(index);
  return s;
}

ImuState IdealPlant::imu() const {
  ImuState s;
  s.specific_force_mps2 = {0.0, 0.0, p::kStandardGravity};
  s.angular_rate_rad_s = {};
  return s;
}

FootSensors IdealPlant::foot(Foot) const {
  FootSensors f;
  const double per_sensor = config_.mass_kg * p::kStandardGravity / 2.0 / 4.0;
  f.fsr_newton = {per_sensor, per_sensor, per_sensor, per_sensor};
  f.loaded = true;
  f.cop_x_m = f.cop_y_m = 0.0;
  return f;
}

}  // namespace darwin::sim
