#pragma once
// MX-28 servo, firmware 0x1E (model 29), as set up on a DARwIn-OP (docs/dynamixel-cm730-mx28.md §4,
// §5.4; summary docs/hardware.md).
//
//  * EEPROM (addresses < 24) persists across servo-rail power cycles; RAM gets its power-on values
//    (torque off, goal = present position, TORQUE_LIMIT = MAX_TORQUE, LOCK 0) at every power-up.
//  * GOAL_POSITION outside [CW, CCW] angle limit (joint mode): stored clamped, status carries 0x02.
//    Wheel mode (CW = CCW = 0) stores the goal unclamped.
//  * Writing GOAL_POSITION switches torque on (Mx28Options::torque_on_goal_write, default on; the
//    framework relies on it, §4.1, UNCONFIRMED in a manual).
//  * Conditions reported in every status packet: input voltage outside [LOW, HIGH]_LIMIT_VOLTAGE, present
//    temperature above HIGH_LIMIT_TEMPERATURE, plus bits raised by fault injection (overload, overheat,
//    voltage). A condition that appears while its bit is in ALARM_SHUTDOWN drops TORQUE_LIMIT to 0 (torque
//    cut) until the host writes TORQUE_LIMIT again; ALARM_LED bits light the alarm LED.
//  * MOVING = 1 while torque is on and |goal - present| > kMovingDeadband counts.
//  * Every change of TORQUE_ENABLE, gains, goal, moving speed or torque limit, and every power-up,
//    hands a ServoCommand to the plant.
#include <array>
#include <cstdint>
#include <optional>

#include "darwin/sim/bus/dxl_firmware.hpp"
#include "darwin/sim/plant.hpp"

namespace darwin::sim {

struct Mx28Options : DxlOptions {
  bool torque_on_goal_write = true;
};

// The EEPROM a DARwIn-OP servo carries after the ROBOTIS firmware installer (§4.1 "DARwIn" column,
// §5.4 limits). Baud 1 (1 Mbps) is assumed (§10.6). Joints whose stock limit is 4096 (shoulder pitch 1/2,
// head pan 19: the installer's out-of-range write is refused by the servo) keep the factory 0..4095;
// MAX_TORQUE stays at the factory 1023 for the same reason (the installer writes 4095).
struct Mx28Setup {
  std::uint8_t id = 1;
  std::uint8_t baud = 1;
  std::uint8_t return_delay = 0;
  std::uint16_t cw_limit = 0, ccw_limit = 4095;
  std::uint8_t high_limit_voltage = 140;
};
Mx28Setup darwin_servo_setup(std::uint8_t id);  // id 1..20

inline constexpr int kMovingDeadband = 2;  // counts

class Mx28 final : public DxlFirmware {
 public:
  // `index` is the plant's servo index (ID - 1 at construction; it stays when the ID is rewritten).
  Mx28(int index, Plant& plant, const Mx28Setup& setup, const Mx28Options& options = {});

  int index() const { return index_; }
  // Pulls present position/speed/load/voltage/temperature from the plant, evaluates conditions
  // (alarm shutdown) and MOVING. Called by the bus after each plant step and at power-up.
  void update_from_plant();
  // Fault injection: error bits (input voltage 0x01, overheating 0x04, overload 0x20) forced on/off.
  void set_injected_errors(std::uint8_t bits);
  std::uint8_t injected_errors() const { return injected_; }
  std::uint8_t active_conditions() const { return conditions_; }
  bool alarm_led() const;  // some active condition is in ALARM_LED
  const ServoCommand& command() const { return command_; }
  // Start-up shortcut (StartState): goal (counts, clamped to the angle limits; nullopt = present
  // position) and torque, as if the host had written them. Needs the rail on.
  void start_holding(std::optional<std::uint16_t> goal, bool torque_on);

 public:
  // GOAL_POSITION writes outside [CW, CCW] (clamped, angle-limit error bit) since start-up: a
  // controller should never send one.
  std::uint64_t goals_outside_limits() const { return goals_outside_limits_; }

 protected:
  std::uint8_t condition_bits() const override { return conditions_; }
  std::uint8_t before_store(std::uint8_t address, std::span<std::uint8_t> data) override;
  void after_store(std::uint8_t address, std::uint8_t length) override;
  void on_power_up() override;
  void on_power_down() override;

 private:
  void send_command();
  void evaluate_conditions();

  int index_;
  Plant& plant_;
  Mx28Options mx_options_;
  std::uint8_t injected_ = 0;
  std::uint8_t conditions_ = 0;
  std::uint64_t goals_outside_limits_ = 0;
  ServoCommand command_{};
};

}  // namespace darwin::sim
