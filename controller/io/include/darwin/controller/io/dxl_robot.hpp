#pragma once
// DxlRobot: the DARwIn-OP as the controller sees it, over a Dynamixel bus (real CM730 or darwin-sim;
// the code cannot tell and does not ask). One narrow interface in the ros2_control spirit:
// connect() once, then write() + read() every control period. SI units and servo angles in radians
// here; counts exist only inside this file's implementation and protocols/.
//
// connect() follows the framework's start-up (docs/dynamixel-cm730-mx28.md §6.1): DXL power on (WRITE
// 200/24 = 1), head LED orange ("checking"), settle, then READ the present position of every servo
// 1..20. Any servo that does not answer is an error: nothing that moves is sent. Before any motion it
// checks (StartupChecks): the CM730's model number, every servo's model number and firmware version,
// no alarm bit (input voltage, overheating, overload) in any reply, and the supply voltage. A failed
// check turns the head LED red and returns FailedCheck naming every problem. It also reads each
// servo's CW/CCW angle limits (what the firmware enforces) so goals are clamped to them, and detects
// the FSR feet.
//
// Per period: one SYNC_WRITE (D, I, P, reserved, goal L/H from address 26 for all 20 servos) and one
// BULK_READ (CM730 24..53, each servo 36..41, FSR 26..35 when present).
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "darwin/controller/io/robot.hpp"
#include "darwin/hil/bus_master.hpp"
#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/darwin_ids.hpp"
#include "darwin/protocols/units.hpp"

namespace darwin::controller::io {

// What connect() checks before anything moves. The defaults are the DARwIn-OP's parts
// (docs/dynamixel-cm730-mx28.md): CM730 model 0x7300; MX-28 model 29 with firmware >= 27 (0x1B; the
// ROBOTIS framework refuses its 4096-step motion files on older versions); the MX-28's supply range
// starts at 10 V (ROBOTIS MX-28 e-manual, "Operating voltage 10 ~ 14.8 V").
struct StartupChecks {
  bool enabled = true;
  std::uint16_t cm730_model = protocols::cm730::kModelNumber;
  std::uint16_t servo_model = protocols::mx28::kModelNumber;
  std::uint8_t min_servo_firmware = 27;
  double min_voltage_v = 10.0;
};

// What connect() found (for the start-up line and the log).
struct StartupReport {
  std::uint16_t cm730_model = 0;
  std::uint8_t cm730_firmware = 0;
  std::uint8_t min_servo_firmware = 255, max_servo_firmware = 0;  // over the servos that answered
  double voltage_v = 0;
  int servos = 0;
  bool fsr_left = false, fsr_right = false;
};

struct DxlRobotConfig {
  protocols::ImuConvention imu;
  std::chrono::milliseconds power_on_settle{300};  // the framework sleeps 300 ms after power-on
  bool detect_fsr = true;
  // Servos the robot must have; all of 1..20 by default.
  std::uint8_t first_servo = protocols::kFirstServoId, last_servo = protocols::kLastServoId;
  StartupChecks checks;
};

class DxlRobot final : public Robot {
 public:
  DxlRobot(hil::BusMaster& bus, DxlRobotConfig config = {});

  HwResult connect();
  bool connected() const { return connected_; }

  // Present position of every servo as read at connect().
  const std::array<double, kJoints>& initial_position_rad() const override { return initial_; }
  // The firmware's CW/CCW limits, read at connect(), as servo angles.
  double min_position_rad(int index) const { return min_rad_[index]; }
  double max_position_rad(int index) const { return max_rad_[index]; }
  bool has_fsr() const { return fsr_present_[0] || fsr_present_[1]; }
  const StartupReport& startup_report() const { return report_; }

  // Goals are clamped to the servo's limits; `clamped` (if given) counts joints that were.
  HwResult write(const JointTargets& targets, int* clamped = nullptr);
  HwResult read(RobotState& state);
  // write() then read() as one bus exchange: the SYNC_WRITE and the BULK_READ leave in one link write
  // (hil::BusMaster::sync_write_bulk_read; same bytes). `while_waiting` (may be empty) runs while the
  // devices answer. Returns the SYNC_WRITE's failure if it failed (LinkLost if either saw the link go),
  // otherwise the BULK_READ's result; `state` is updated either way, as read() does.
  HwResult exchange(const JointTargets& targets, RobotState& state, int* clamped = nullptr,
                    const std::function<void()>& while_waiting = {}) override;
  // Torque off on every servo (broadcast WRITE TORQUE_ENABLE = 0): the robot goes limp.
  HwResult release() override;
  // One WRITE to the CM730 of LED_PANNEL, LED_HEAD and LED_EYE (addresses 25..29).
  HwResult set_indicators(const Indicators& indicators) override;
  // One WRITE of TORQUE_LIMIT (34) to servo index + 1.
  HwResult set_torque_limit(int index, double fraction) override;

  hil::BusMaster& bus() { return bus_; }
  hil::BusStats bus_stats() const override { return bus_.bus_stats(); }

 private:
  int encode_goals(const JointTargets& targets);  // fills sync_data_; returns the number clamped
  void decode(RobotState& state);                 // from bulk_
  // The checks of StartupChecks that need the CM730 (after the servos were read); "" when all pass.
  std::string check_cm730();
  hil::BusMaster& bus_;
  DxlRobotConfig config_;
  bool connected_ = false;
  StartupReport report_;
  std::array<double, kJoints> initial_{};
  std::array<double, kJoints> min_rad_{}, max_rad_{};
  std::array<std::uint16_t, kJoints> min_count_{}, max_count_{};
  std::array<bool, 2> fsr_present_{};  // right, left
  std::array<std::uint8_t, kJoints> ids_{};
  int servo_count_ = 0;
  std::array<std::uint8_t, kJoints * 6> sync_data_{};
  hil::BulkRead bulk_;
};

}  // namespace darwin::controller::io
