#pragma once
// The narrow interface between the emulated bus devices (CM730, MX-28 firmware, FSR boards) and the
// physical robot behind them. The devices own the control tables and the firmware rules; a Plant owns
// physics. Everything here is SI (m, s, rad, N, N·m, V, °C) except the servo gain registers, which are
// handed over raw because their meaning (Kp = P/8, ...) is part of the actuator model.
#include <array>
#include <cstdint>

namespace darwin::sim {

inline constexpr int kServoCount = 20;  // MX-28 IDs 1..20; index = ID - 1

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

// What the MX-28 firmware hands its motor driver each time a register changes.
struct ServoCommand {
  bool torque_enabled = false;
  double goal_position_rad = 0.0;     // servo angle, (value - 2048) * 2π/4096, sign per darwin-op-model.md §7
  double moving_speed_rad_s = 0.0;    // 0 = no set-point speed limit (register 0)
  double torque_limit_fraction = 1.0; // Torque Limit register / 1023, 0..1
  std::uint8_t p_gain = 32, i_gain = 0, d_gain = 0;  // raw registers 28, 27, 26
};

struct ServoState {
  double position_rad = 0.0;     // servo angle, same convention as the goal
  double velocity_rad_s = 0.0;
  double load_fraction = 0.0;    // signed output torque / stall torque, -1..1 (positive = CCW)
  double voltage_v = 12.0;
  double temperature_c = 35.0;
};

// Trunk inertial sensor readings in the robot body frame (x forward, y left, z up): the accelerometer's
// specific force (reads +g on z when upright and still) and the gyro's angular rate.
struct ImuState {
  Vec3 specific_force_mps2{0.0, 0.0, 9.81};
  Vec3 angular_rate_rad_s{};
};

// One foot's four force-sensitive resistors (N) and its centre of pressure in the sole frame (m).
struct FootSensors {
  std::array<double, 4> fsr_newton{};
  bool loaded = false;
  double cop_x_m = 0.0, cop_y_m = 0.0;
};

enum class Foot { Right = 0, Left = 1 };

class Plant {
 public:
  virtual ~Plant() = default;

  // The CM730's DXL power switch. While off, servos are limp and their commands are ignored.
  virtual void set_servo_power(bool on) = 0;
  virtual void set_servo_command(int index, const ServoCommand& command) = 0;

  // Advance physics by dt seconds (a multiple of the plant's own step is not required).
  virtual void advance(double dt_s) = 0;
  virtual double time_s() const = 0;

  virtual ServoState servo_state(int index) const = 0;
  virtual ImuState imu() const = 0;
  virtual FootSensors foot(Foot foot) const = 0;
  virtual double supply_voltage_v() const = 0;
  // CM730 BUTTON register bits (bit0 MODE, bit1 START), driven by a scenario.
  virtual std::uint8_t buttons() const = 0;
};

}  // namespace darwin::sim
