#include "darwin/sim/bus/mx28.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "darwin/protocols/units.hpp"

namespace darwin::sim {

namespace p = darwin::protocols;
namespace mx = darwin::protocols::mx28;

namespace {
// dynamixel-cm730-mx28.md §5.4, from the framework's dxl_monitor reset / firmware installer (deg -> counts, trunc(a*11.378)+2048).
struct Limits {
  std::uint16_t cw, ccw;
};
constexpr std::array<Limits, kServoCount> kDarwinLimits{{
    {0, 4095},     // 1 R_SHOULDER_PITCH: stock writes 4096 (refused) -> factory limits
    {0, 4095},     // 2 L_SHOULDER_PITCH
    {1195, 3584},  // 3 R_SHOULDER_ROLL
    {512, 2901},   // 4 L_SHOULDER_ROLL
    {968, 2844},   // 5 R_ELBOW
    {1252, 3128},  // 6 L_ELBOW
    {649, 2651},   // 7 R_HIP_YAW
    {1445, 3447},  // 8 L_HIP_YAW
    {1536, 2719},  // 9 R_HIP_ROLL
    {1377, 2560},  // 10 L_HIP_ROLL
    {911, 2377},   // 11 R_HIP_PITCH
    {1719, 3185},  // 12 L_HIP_PITCH
    {1980, 3527},  // 13 R_KNEE
    {569, 2116},   // 14 L_KNEE
    {1229, 2958},  // 15 R_ANKLE_PITCH
    {1138, 2867},  // 16 L_ANKLE_PITCH
    {1548, 2764},  // 17 R_ANKLE_ROLL
    {1332, 2548},  // 18 L_ANKLE_ROLL
    {0, 4095},     // 19 HEAD_PAN: stock writes 4096 (refused) -> factory limits
    {1764, 2673},  // 20 HEAD_TILT
}};

bool touches(std::uint8_t address, std::uint8_t length, std::uint8_t item, std::uint8_t size) {
  return address < item + size && item < address + length;
}
}  // namespace

Mx28Setup darwin_servo_setup(std::uint8_t id) {
  Mx28Setup s;
  s.id = id;
  if (id >= 1 && id <= kServoCount) {
    s.cw_limit = kDarwinLimits[id - 1].cw;
    s.ccw_limit = kDarwinLimits[id - 1].ccw;
  }
  return s;
}

Mx28::Mx28(int index, Plant& plant, const Mx28Setup& setup, const Mx28Options& options)
    : DxlFirmware(p::mx28_table(), options), index_(index), plant_(plant), mx_options_(options) {
  load_defaults(/*eeprom=*/true, /*ram=*/true);
  mem_[p::common::kId] = setup.id;
  mem_[p::common::kBaudRate] = setup.baud;
  mem_[p::common::kReturnDelayTime] = setup.return_delay;
  poke_word(mx::kCwAngleLimit, setup.cw_limit);
  poke_word(mx::kCcwAngleLimit, setup.ccw_limit);
  mem_[mx::kHighLimitVoltage] = setup.high_limit_voltage;
}

void Mx28::on_power_up() {
  conditions_ = 0;
  poke_word(mx::kTorqueLimit, std::min<std::uint16_t>(peek_word(mx::kMaxTorque), 1023));
  update_from_plant();  // present values; a condition present at power-up may cut torque at once
  poke_word(mx::kGoalPosition, peek_word(mx::kPresentPosition));
  mem_[mx::kMoving] = 0;
  send_command();
}

void Mx28::start_holding(std::optional<std::uint16_t> goal, bool torque_on) {
  if (!powered_) return;
  if (goal) {
    const std::uint16_t cw = peek_word(mx::kCwAngleLimit), ccw = peek_word(mx::kCcwAngleLimit);
    const bool wheel = cw == 0 && ccw == 0;
    poke_word(mx::kGoalPosition, wheel ? *goal : std::clamp(*goal, cw, ccw));
  }
  mem_[mx::kTorqueEnable] = torque_on ? 1 : 0;
  send_command();
}

void Mx28::on_power_down() {
  command_.torque_enabled = false;
}

std::uint8_t Mx28::before_store(std::uint8_t address, std::span<std::uint8_t> data) {
  std::uint8_t err = 0;
  if (!touches(address, static_cast<std::uint8_t>(data.size()), mx::kGoalPosition, 2)) return 0;
  // Resulting goal (partial-word writes keep the other byte).
  auto byte_at = [&](std::uint8_t a) {
    return (a >= address && a < address + data.size()) ? data[a - address] : mem_[a];
  };
  std::uint16_t goal = static_cast<std::uint16_t>(byte_at(mx::kGoalPosition) | (byte_at(mx::kGoalPosition + 1) << 8));
  const std::uint16_t cw = peek_word(mx::kCwAngleLimit), ccw = peek_word(mx::kCcwAngleLimit);
  const bool wheel = cw == 0 && ccw == 0;
  if (!wheel && (goal < cw || goal > ccw)) {
    err = p::error_bit::kAngleLimit;
    ++goals_outside_limits_;
    goal = std::clamp(goal, cw, ccw);
    for (std::uint8_t a = mx::kGoalPosition; a < mx::kGoalPosition + 2; ++a)
      if (a >= address && a < address + data.size())
        data[a - address] = static_cast<std::uint8_t>(a == mx::kGoalPosition ? goal & 0xFF : goal >> 8);
    // A clamped partial write still has to land whole.
    poke_word(mx::kGoalPosition, goal);
  }
  return err;
}

void Mx28::after_store(std::uint8_t address, std::uint8_t length) {
  if (mx_options_.torque_on_goal_write && touches(address, length, mx::kGoalPosition, 2))
    mem_[mx::kTorqueEnable] = 1;
  const bool relevant = touches(address, length, mx::kTorqueEnable, 1) ||
                        touches(address, length, mx::kDGain, 3) ||
                        touches(address, length, mx::kGoalPosition, 2) ||
                        touches(address, length, mx::kMovingSpeed, 2) ||
                        touches(address, length, mx::kTorqueLimit, 2);
  if (relevant) {
    evaluate_conditions();
    send_command();
  }
}

void Mx28::send_command() {
  command_.torque_enabled = powered_ && mem_[mx::kTorqueEnable] != 0;
  command_.goal_position_rad = p::servo_counts_to_radians(peek_word(mx::kGoalPosition));
  command_.moving_speed_rad_s = p::moving_speed_to_rad_per_s(peek_word(mx::kMovingSpeed));
  command_.torque_limit_fraction = p::torque_limit_to_fraction(peek_word(mx::kTorqueLimit));
  command_.p_gain = mem_[mx::kPGain];
  command_.i_gain = mem_[mx::kIGain];
  command_.d_gain = mem_[mx::kDGain];
  plant_.set_servo_command(index_, command_);
}

void Mx28::set_injected_errors(std::uint8_t bits) {
  injected_ = static_cast<std::uint8_t>(bits & (p::error_bit::kInputVoltage | p::error_bit::kOverheating |
                                                p::error_bit::kOverload));
  if (powered_) evaluate_conditions();
}

bool Mx28::alarm_led() const { return (conditions_ & mem_[mx::kAlarmLed]) != 0; }

void Mx28::evaluate_conditions() {
  std::uint8_t now = injected_;
  const std::uint8_t volts = mem_[mx::kPresentVoltage];
  if (volts < mem_[mx::kLowLimitVoltage] || volts > mem_[mx::kHighLimitVoltage]) now |= p::error_bit::kInputVoltage;
  if (mem_[mx::kPresentTemperature] > mem_[mx::kHighLimitTemperature]) now |= p::error_bit::kOverheating;
  const std::uint8_t rising = static_cast<std::uint8_t>(now & ~conditions_);
  conditions_ = now;
  if (rising & mem_[mx::kAlarmShutdown]) {
    poke_word(mx::kTorqueLimit, 0);  // torque cut until TORQUE_LIMIT is written again
    send_command();
  }
}

void Mx28::update_from_plant() {
  if (!powered_) return;
  const ServoState s = plant_.servo_state(index_);
  poke_word(mx::kPresentPosition, p::radians_to_servo_counts(s.position_rad));
  poke_word(mx::kPresentSpeed, p::rad_per_s_to_present_speed(s.velocity_rad_s));
  poke_word(mx::kPresentLoad, p::fraction_to_present_load(s.load_fraction));
  mem_[mx::kPresentVoltage] = p::volts_to_tenths(s.voltage_v);
  mem_[mx::kPresentTemperature] =
      static_cast<std::uint8_t>(std::clamp<long>(std::lround(s.temperature_c), 0, 255));
  const int err = std::abs(static_cast<int>(peek_word(mx::kGoalPosition)) - peek_word(mx::kPresentPosition));
  mem_[mx::kMoving] = (mem_[mx::kTorqueEnable] && peek_word(mx::kTorqueLimit) > 0 && err > kMovingDeadband) ? 1 : 0;
  evaluate_conditions();
}

}  // namespace darwin::sim
