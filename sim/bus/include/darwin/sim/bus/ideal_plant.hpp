#pragma once
// IdealPlant: a named test plant with no dynamics worth the name, so bus behaviour can be checked
// exactly. Each servo with power and torque (and a non-zero torque limit) moves straight toward its
// goal at the MX-28 no-load speed (55 rpm at 12 V, §4.2) or its MOVING_SPEED if lower; with torque off
// (or the rail off) it stays where it is, limp, with speed 0. Load is always 0. The trunk is upright and
// still: the IMU reads gravity (+g on z) and no rotation. The feet share the robot's weight evenly,
// each FSR a quarter of its foot's share, centre of pressure in the middle of the sole.
#include <array>
#include <cstdint>

#include "darwin/sim/plant.hpp"

namespace darwin::sim {

struct IdealPlantConfig {
  // Servo counts at start-up: motion page 15 "sit down" (§5.3), how a DARwIn rests when powered off.
  std::array<std::uint16_t, kServoCount> initial_counts{1500, 2517, 1834, 2283, 2380, 1710, 2043, 2033, 2057, 2043,
                                                         1277, 2797, 3513, 571,  2843, 1240, 2077, 2037, 2050, 2173};
  double no_load_speed_rad_s = 55.0 * 2.0 * 3.14159265358979323846 / 60.0;
  double mass_kg = 2.925;          // darwin-op-model.md §4
  double supply_voltage_v = 12.0;
  double servo_temperature_c = 35.0;
};

class IdealPlant final : public Plant {
 public:
  explicit IdealPlant(const IdealPlantConfig& config = {});

  void set_servo_power(bool on) override { power_ = on; }
  void set_servo_command(int index, const ServoCommand& command) override;
  void advance(double dt_s) override;
  double time_s() const override { return time_s_; }
  ServoState servo_state(int index) const override;
  ImuState imu() const override;
  FootSensors foot(Foot foot) const override;
  double supply_voltage_v() const override { return config_.supply_voltage_v; }
  std::uint8_t buttons() const override { return buttons_; }

  // Test hooks.
  bool servo_power() const { return power_; }
  const ServoCommand& command(int index) const { return commands_.at(index); }
  void set_buttons(std::uint8_t bits) { buttons_ = bits; }
  void set_supply_voltage(double v) { config_.supply_voltage_v = v; }
  void set_temperature(int index, double c) { temperature_.at(index) = c; }
  void set_position(int index, double rad) { position_.at(index) = rad; }

 private:
  IdealPlantConfig config_;
  bool power_ = false;
  double time_s_ = 0.0;
  std::uint8_t buttons_ = 0;
  std::array<ServoCommand, kServoCount> commands_{};
  std::array<double, kServoCount> position_{};
  std::array<double, kServoCount> velocity_{};
  std::array<double, kServoCount> temperature_{};
};

}  // namespace darwin::sim
