#pragma once
// Control tables of the DARwIn-OP bus devices: CM730 (ID 200, fw 0x13), MX-28 (fw 0x1E) and the FSR
// foot boards (IDs 111/112). One table per device, used by the emulator, the bench tool and the
// controller alike: nobody else writes an address literal. Source: dynamixel-cm730-mx28.md §3, §4, §7.
#include <cstdint>
#include <span>
#include <string_view>

namespace darwin::protocols {

enum class Access : std::uint8_t { ReadOnly, ReadWrite };
enum class Area : std::uint8_t { Eeprom, Ram };

struct Register {
  std::string_view name;
  std::uint8_t address = 0;
  std::uint8_t size = 1;  // 1 or 2 bytes (little-endian)
  Access access = Access::ReadOnly;
  Area area = Area::Ram;
  bool has_default = false;
  std::uint16_t default_value = 0;
  std::uint16_t min = 0, max = 0;  // accepted by a WRITE (whole item); meaningless for read-only
  std::string_view unit;           // human-readable unit / encoding
};

struct ControlTable {
  std::string_view device;
  std::uint16_t model_number = 0;
  std::uint8_t length = 0;  // bytes a READ may address: 0 .. length-1
  std::span<const Register> registers;

  // The register that contains `address` (either byte of a word), or nullptr.
  const Register* at(std::uint8_t address) const;
  // Case-insensitive lookup by name, e.g. "GOAL_POSITION".
  const Register* find(std::string_view name) const;
};

const ControlTable& cm730_table();
const ControlTable& mx28_table();
const ControlTable& fsr_table();
// The table for a model number, or nullptr.
const ControlTable* table_for_model(std::uint16_t model_number);
// A human name for a model number ("MX-28", "CM-730", "FSR"), or "unknown".
std::string_view model_name(std::uint16_t model_number);

// Addresses shared by every Dynamixel 1.0 device.
namespace common {
inline constexpr std::uint8_t kModelNumber = 0;
inline constexpr std::uint8_t kVersion = 2;
inline constexpr std::uint8_t kId = 3;
inline constexpr std::uint8_t kBaudRate = 4;
inline constexpr std::uint8_t kReturnDelayTime = 5;
inline constexpr std::uint8_t kReturnLevel = 16;
}  // namespace common

namespace cm730 {
inline constexpr std::uint8_t kId = 200;
inline constexpr std::uint16_t kModelNumber = 0x7300;
inline constexpr std::uint8_t kFirmwareVersion = 0x13;
inline constexpr std::uint8_t kDxlPower = 24;
inline constexpr std::uint8_t kLedPanel = 25;
inline constexpr std::uint8_t kLedHead = 26;
inline constexpr std::uint8_t kLedEye = 28;
inline constexpr std::uint8_t kButton = 30;
inline constexpr std::uint8_t kGyroZ = 38;
inline constexpr std::uint8_t kGyroY = 40;
inline constexpr std::uint8_t kGyroX = 42;
inline constexpr std::uint8_t kAccelX = 44;
inline constexpr std::uint8_t kAccelY = 46;
inline constexpr std::uint8_t kAccelZ = 48;
inline constexpr std::uint8_t kVoltage = 50;
inline constexpr std::uint8_t kLeftMic = 51;
inline constexpr std::uint8_t kAdcFirst = 51;   // ADC channel k at 51 + 2(k-1), k = 1..15
inline constexpr std::uint8_t kRightMic = 67;
inline constexpr std::uint8_t kTableLength = 90;
// The framework's bulk-read entry for the CM730: 30 bytes from DXL_POWER (24..53).
inline constexpr std::uint8_t kBulkReadStart = kDxlPower;
inline constexpr std::uint8_t kBulkReadLength = 30;
// Colours for LED_HEAD / LED_EYE: 5 bits per channel, red in the low bits.
constexpr std::uint16_t make_color(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  return static_cast<std::uint16_t>(((b >> 3) << 10) | ((g >> 3) << 5) | (r >> 3));
}
}  // namespace cm730

namespace mx28 {
inline constexpr std::uint16_t kModelNumber = 29;
inline constexpr std::uint8_t kFirmwareVersion = 0x1E;
inline constexpr std::uint8_t kCwAngleLimit = 6;
inline constexpr std::uint8_t kCcwAngleLimit = 8;
inline constexpr std::uint8_t kHighLimitTemperature = 11;
inline constexpr std::uint8_t kLowLimitVoltage = 12;
inline constexpr std::uint8_t kHighLimitVoltage = 13;
inline constexpr std::uint8_t kMaxTorque = 14;
inline constexpr std::uint8_t kAlarmLed = 17;
inline constexpr std::uint8_t kAlarmShutdown = 18;
inline constexpr std::uint8_t kTorqueEnable = 24;
inline constexpr std::uint8_t kLed = 25;
inline constexpr std::uint8_t kDGain = 26;
inline constexpr std::uint8_t kIGain = 27;
inline constexpr std::uint8_t kPGain = 28;
inline constexpr std::uint8_t kReserved29 = 29;
inline constexpr std::uint8_t kGoalPosition = 30;
inline constexpr std::uint8_t kMovingSpeed = 32;
inline constexpr std::uint8_t kTorqueLimit = 34;
inline constexpr std::uint8_t kPresentPosition = 36;
inline constexpr std::uint8_t kPresentSpeed = 38;
inline constexpr std::uint8_t kPresentLoad = 40;
inline constexpr std::uint8_t kPresentVoltage = 42;
inline constexpr std::uint8_t kPresentTemperature = 43;
inline constexpr std::uint8_t kRegistered = 44;
inline constexpr std::uint8_t kMoving = 46;
inline constexpr std::uint8_t kLock = 47;
inline constexpr std::uint8_t kPunch = 48;
inline constexpr std::uint8_t kTableLength = 74;
inline constexpr std::uint8_t kEepromEnd = 24;  // addresses below this are EEPROM (LOCK protects them)
// The framework's per-cycle SYNC_WRITE block: D, I, P, reserved, goal L, goal H (§6.2).
inline constexpr std::uint8_t kSyncWriteStart = kDGain;
inline constexpr std::uint8_t kSyncWriteLength = 6;
// Present position, speed, load: 6 bytes from 36 (the Webots-style bulk entry).
inline constexpr std::uint8_t kBulkReadStart = kPresentPosition;
inline constexpr std::uint8_t kBulkReadLength = 6;
}  // namespace mx28

namespace fsr {
inline constexpr std::uint16_t kModelNumber = 0x0154;
inline constexpr std::uint8_t kFirmwareVersion = 0x11;
inline constexpr std::uint8_t kRightFootId = 111;
inline constexpr std::uint8_t kLeftFootId = 112;
inline constexpr std::uint8_t kLed = 25;
inline constexpr std::uint8_t kFsr1 = 26;  // FSR1..4 at 26, 28, 30, 32: force in mN
inline constexpr std::uint8_t kFsrX = 34;  // centre of pressure 0..254, 255 = no load
inline constexpr std::uint8_t kFsrY = 35;
inline constexpr std::uint8_t kPresentVoltage = 42;
inline constexpr std::uint8_t kRegistered = 44;
inline constexpr std::uint8_t kLock = 47;
inline constexpr std::uint8_t kTableLength = 48;
inline constexpr std::uint8_t kNoLoad = 255;
inline constexpr std::uint8_t kBulkReadStart = kFsr1;
inline constexpr std::uint8_t kBulkReadLength = 10;
}  // namespace fsr

}  // namespace darwin::protocols
