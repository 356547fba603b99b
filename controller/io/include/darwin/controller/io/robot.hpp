#pragma once
// Robot: what a control loop needs of the robot, once connected, every period: one exchange (goals
// out, sensors in), the pose it started from, a way to go limp, its LEDs, and the bus counters. DxlRobot is the
// real one (over a Dynamixel bus); tests put a fake behind the same interface. SI units and servo
// angles in radians, index = servo ID - 1.
#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "darwin/hil/bus_master.hpp"
#include "darwin/protocols/darwin_ids.hpp"
#include "darwin/protocols/units.hpp"

namespace darwin::controller::io {

inline constexpr int kJoints = protocols::kJointCount;

struct JointTargets {
  std::array<double, kJoints> position_rad{};  // servo angles, index = ID - 1
  std::array<std::uint8_t, kJoints> p_gain{};  // MX-28 register units (Kp = P/8)
  std::array<std::uint8_t, kJoints> i_gain{};
  std::array<std::uint8_t, kJoints> d_gain{};
  JointTargets() { p_gain.fill(32); }
};

struct FootReading {
  bool present = false;  // the board answered at connect()
  bool valid = false;    // it answered this period
  std::array<double, 4> fsr_newton{};
  std::uint8_t cop_x = 255, cop_y = 255;  // 255 = no load
};

// The CM730's LEDs: the back panel's three (bits 0..2) and the head and eye RGB LEDs, 15-bit colours
// (protocols::cm730::make_color). Written with set_indicators(); read back in every exchange.
struct Indicators {
  std::uint8_t panel = 0;
  std::uint16_t head = 0, eye = 0;
  bool operator==(const Indicators&) const = default;
};

struct RobotState {
  std::array<double, kJoints> position_rad{};
  std::array<double, kJoints> velocity_rad_s{};
  std::array<double, kJoints> load_fraction{};  // PRESENT_LOAD, -1..1 of max torque (positive = CCW)
  std::array<bool, kJoints> joint_valid{};
  // ERROR byte of each servo's reply this period (0 when it did not answer): alarm bits 0x01 input
  // voltage, 0x04 overheating, 0x20 overload; 0x02 angle limit (a goal outside CW/CCW).
  std::array<std::uint8_t, kJoints> servo_error{};
  bool imu_valid = false;
  protocols::BodyVector specific_force_mps2;  // body frame x fwd, y left, z up
  protocols::BodyVector angular_rate_rad_s;
  std::uint8_t buttons = 0;           // CM730 BUTTON as read (bit values: see the walk config's buttons.*)
  Indicators indicators;              // the CM730's LED registers as read back this period
  bool cm730_valid = false;           // the CM730 answered this period (buttons, indicators, voltage)
  bool dxl_power = true;              // CM730 DXL_POWER as read (false: the servos' supply is off)
  double voltage_v = 0.0;
  FootReading right_foot, left_foot;
  int devices_answered = 0, devices_expected = 0;
};

enum class HwStatus : std::uint8_t {
  Ok,
  NoCm730,        // CM730 did not answer the power-on write
  MissingServos,  // at least one servo of 1..20 did not answer
  FailedCheck,    // everything answered, but a start-up check failed (model, firmware, voltage, alarm)
  BusError,       // a per-period transaction failed (see message); the next period may succeed
  LinkLost,       // the port itself failed (device unplugged, pty closed): nothing more will get through
  NotConnected,
};

struct HwResult {
  HwStatus status = HwStatus::Ok;
  std::string message;
  bool ok() const { return status == HwStatus::Ok; }
};

class Robot {
 public:
  virtual ~Robot() = default;

  // Present position of every servo when the robot was connected.
  virtual const std::array<double, kJoints>& initial_position_rad() const = 0;
  // Sends `targets` and reads the sensors into `state` (updated even on failure). `clamped` (may be
  // null) counts goals clamped to the servo limits; `while_waiting` (may be empty) runs while the
  // robot answers. BusError: this period failed, the next may not; LinkLost: nothing more will get through.
  virtual HwResult exchange(const JointTargets& targets, RobotState& state, int* clamped,
                            const std::function<void()>& while_waiting) = 0;
  // Torque off on every servo: the robot goes limp.
  virtual HwResult release() = 0;
  // Sets the CM730's LEDs (one write; the next exchange reads them back into RobotState::indicators).
  virtual HwResult set_indicators(const Indicators& indicators) = 0;
  // Sets servo `index`'s TORQUE_LIMIT to `fraction` of its maximum: after an alarm shutdown (the
  // firmware set it to 0) the servo holds again, with at most that torque.
  virtual HwResult set_torque_limit(int index, double fraction) = 0;
  // Transactions, retries, ... since the bus was opened.
  virtual hil::BusStats bus_stats() const = 0;
};

}  // namespace darwin::controller::io
