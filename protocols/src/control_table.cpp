#include "darwin/protocols/control_table.hpp"

#include <array>
#include <cctype>

namespace darwin::protocols {

namespace {

constexpr Register ro(std::string_view name, std::uint8_t addr, std::uint8_t size, std::string_view unit,
                      Area area = Area::Ram) {
  return Register{name, addr, size, Access::ReadOnly, area, false, 0, 0, 0, unit};
}
constexpr Register ro_default(std::string_view name, std::uint8_t addr, std::uint8_t size,
                              std::uint16_t value, std::string_view unit, Area area = Area::Eeprom) {
  return Register{name, addr, size, Access::ReadOnly, area, true, value, 0, 0, unit};
}
constexpr Register rw(std::string_view name, std::uint8_t addr, std::uint8_t size, Area area,
                      std::uint16_t value, std::uint16_t min, std::uint16_t max, std::string_view unit) {
  return Register{name, addr, size, Access::ReadWrite, area, true, value, min, max, unit};
}
// Read-write with no power-up default of its own (the firmware derives it, e.g. goal = present position).
constexpr Register rw_derived(std::string_view name, std::uint8_t addr, std::uint8_t size,
                              std::uint16_t min, std::uint16_t max, std::string_view unit) {
  return Register{name, addr, size, Access::ReadWrite, Area::Ram, false, 0, min, max, unit};
}

constexpr auto E = Area::Eeprom;
constexpr auto M = Area::Ram;

// CM730 firmware 0x13 (CMFW ROM image and gbpParameterRange; EMAN-OP names). LED defaults are the
// firmware's boot colours (head green, eye blue); the e-manual lists 0.
constexpr std::array kCm730Registers{
    ro_default("MODEL_NUMBER", 0, 2, cm730::kModelNumber, "model"),
    ro_default("VERSION", 2, 1, cm730::kFirmwareVersion, "firmware"),
    rw("ID", 3, 1, E, cm730::kId, 0, 253, "id"),
    rw("BAUD_RATE", 4, 1, E, 1, 1, 254, "bps = 2000000/(n+1)"),
    rw("RETURN_DELAY_TIME", 5, 1, E, 0, 0, 254, "2 us"),
    rw("CW_ANGLE_LIMIT", 6, 2, E, 0, 0, 1023, "unused"),
    rw("CCW_ANGLE_LIMIT", 8, 2, E, 1023, 0, 1023, "unused"),
    rw("SYSTEM_DATA2", 10, 1, E, 0, 0, 255, "unused"),
    rw("HIGH_LIMIT_TEMPERATURE", 11, 1, E, 80, 0, 150, "degC, unused"),
    rw("LOW_LIMIT_VOLTAGE", 12, 1, E, 60, 50, 250, "0.1 V, unused"),
    rw("HIGH_LIMIT_VOLTAGE", 13, 1, E, 190, 50, 250, "0.1 V, unused"),
    rw("MAX_TORQUE", 14, 2, E, 0x3FF, 0, 1023, "unused"),
    rw("RETURN_LEVEL", 16, 1, E, 2, 0, 2, "0 ping, 1 +read, 2 all"),
    rw("ALARM_LED", 17, 1, E, 0x24, 0, 0x7F, "error mask, unused"),
    rw("ALARM_SHUTDOWN", 18, 1, E, 0x24, 0, 0x7F, "error mask, unused"),
    rw("DXL_POWER", 24, 1, M, 0, 0, 1, "0 off, 1 servo rail on"),
    rw("LED_PANNEL", 25, 1, M, 0, 0, 7, "bit0 LED2, bit1 LED3, bit2 LED4"),
    rw("LED_HEAD", 26, 2, M, 0x03E0, 0, 0x7FFF, "15-bit BGR555"),
    rw("LED_EYE", 28, 2, M, 0x7C00, 0, 0x7FFF, "15-bit BGR555"),
    ro("BUTTON", 30, 1, "bit0 MODE, bit1 START"),
    ro("GYRO_Z", 38, 2, "counts, 512 = 0 rad/s"),
    ro("GYRO_Y", 40, 2, "counts, 512 = 0 rad/s"),
    ro("GYRO_X", 42, 2, "counts, 512 = 0 rad/s"),
    ro("ACCEL_X", 44, 2, "counts, 512 = 0, 128/g"),
    ro("ACCEL_Y", 46, 2, "counts, 512 = 0, 128/g"),
    ro("ACCEL_Z", 48, 2, "counts, 512 = 0, 128/g"),
    ro("VOLTAGE", 50, 1, "0.1 V"),
    ro("LEFT_MIC", 51, 2, "10-bit ADC (ADC1)"),
    ro("ADC2", 53, 2, "10-bit ADC"),
    ro("ADC3", 55, 2, "10-bit ADC"),
    ro("ADC4", 57, 2, "10-bit ADC"),
    ro("ADC5", 59, 2, "10-bit ADC"),
    ro("ADC6", 61, 2, "10-bit ADC"),
    ro("ADC7", 63, 2, "10-bit ADC"),
    ro("ADC8", 65, 2, "10-bit ADC"),
    ro("RIGHT_MIC", 67, 2, "10-bit ADC (ADC9)"),
    ro("ADC10", 69, 2, "10-bit ADC"),
    ro("ADC11", 71, 2, "10-bit ADC"),
    ro("ADC12", 73, 2, "10-bit ADC"),
    ro("ADC13", 75, 2, "10-bit ADC"),
    ro("ADC14", 77, 2, "10-bit ADC"),
    ro("ADC15", 79, 2, "10-bit ADC"),
};

// MX-28 firmware 0x1E (EMAN-MX factory defaults and ranges; FW MX28.h names).
constexpr std::array kMx28Registers{
    ro_default("MODEL_NUMBER", 0, 2, mx28::kModelNumber, "model"),
    ro_default("VERSION", 2, 1, mx28::kFirmwareVersion, "firmware"),
    rw("ID", 3, 1, E, 1, 0, 253, "id"),
    rw("BAUD_RATE", 4, 1, E, 34, 0, 254, "bps = 2000000/(n+1)"),
    rw("RETURN_DELAY_TIME", 5, 1, E, 250, 0, 254, "2 us"),
    rw("CW_ANGLE_LIMIT", 6, 2, E, 0, 0, 4095, "position counts"),
    rw("CCW_ANGLE_LIMIT", 8, 2, E, 4095, 0, 4095, "position counts"),
    rw("HIGH_LIMIT_TEMPERATURE", 11, 1, E, 80, 0, 150, "degC"),
    rw("LOW_LIMIT_VOLTAGE", 12, 1, E, 60, 50, 160, "0.1 V"),
    rw("HIGH_LIMIT_VOLTAGE", 13, 1, E, 160, 50, 160, "0.1 V"),
    rw("MAX_TORQUE", 14, 2, E, 1023, 0, 1023, "0.1 %"),
    rw("RETURN_LEVEL", 16, 1, E, 2, 0, 2, "0 ping, 1 +read, 2 all"),
    rw("ALARM_LED", 17, 1, E, 36, 0, 127, "error mask"),
    rw("ALARM_SHUTDOWN", 18, 1, E, 36, 0, 127, "error mask"),
    ro_default("LOW_CALIBRATION", 20, 2, 0, "internal"),
    ro_default("HIGH_CALIBRATION", 22, 2, 1, "internal"),
    rw("TORQUE_ENABLE", 24, 1, M, 0, 0, 1, "0 off, 1 on"),
    rw("LED", 25, 1, M, 0, 0, 1, "0 off, 1 on"),
    rw("D_GAIN", 26, 1, M, 0, 0, 254, "Kd = D*4/1000"),
    rw("I_GAIN", 27, 1, M, 0, 0, 254, "Ki = I*1000/2048"),
    rw("P_GAIN", 28, 1, M, 32, 0, 254, "Kp = P/8"),
    rw("RESERVED_29", 29, 1, M, 0, 0, 255, "reserved"),
    rw_derived("GOAL_POSITION", 30, 2, 0, 4095, "position counts, 2048 centre"),
    rw("MOVING_SPEED", 32, 2, M, 0, 0, 2047, "0.114 rpm, 0 = max"),
    rw_derived("TORQUE_LIMIT", 34, 2, 0, 1023, "0.1 %"),
    ro("PRESENT_POSITION", 36, 2, "position counts"),
    ro("PRESENT_SPEED", 38, 2, "0.114 rpm, bit10 = CW"),
    ro("PRESENT_LOAD", 40, 2, "0.1 %, bit10 = CW"),
    ro("PRESENT_VOLTAGE", 42, 1, "0.1 V"),
    ro("PRESENT_TEMPERATURE", 43, 1, "degC"),
    ro("REGISTERED", 44, 1, "1 after REG_WRITE"),
    ro("MOVING", 46, 1, "1 while moving"),
    rw("LOCK", 47, 1, M, 0, 0, 1, "1 locks EEPROM"),
    rw("PUNCH", 48, 2, M, 0, 0, 1023, "min current"),
};

// FSR foot board (EMAN-OP; FW FSR.h).
constexpr std::array kFsrRegisters{
    ro_default("MODEL_NUMBER", 0, 2, fsr::kModelNumber, "model"),
    ro_default("VERSION", 2, 1, fsr::kFirmwareVersion, "firmware"),
    rw("ID", 3, 1, E, 100, 0, 253, "id"),
    rw("BAUD_RATE", 4, 1, E, 34, 0, 254, "bps = 2000000/(n+1)"),
    rw("RETURN_DELAY_TIME", 5, 1, E, 250, 0, 254, "2 us"),
    rw("RETURN_LEVEL", 16, 1, E, 2, 0, 2, "0 ping, 1 +read, 2 all"),
    rw("LED", 25, 1, M, 0, 0, 1, "0 off, 1 on"),
    ro("FSR1", 26, 2, "mN"),
    ro("FSR2", 28, 2, "mN"),
    ro("FSR3", 30, 2, "mN"),
    ro("FSR4", 32, 2, "mN"),
    ro("FSR_X", 34, 1, "0..254, 255 = no load"),
    ro("FSR_Y", 35, 1, "0..254, 255 = no load"),
    ro("PRESENT_VOLTAGE", 42, 1, "0.1 V"),
    ro("REGISTERED", 44, 1, "1 after REG_WRITE"),
    rw("LOCK", 47, 1, M, 0, 0, 1, "1 locks EEPROM"),
};

const ControlTable kCm730{"CM-730", cm730::kModelNumber, cm730::kTableLength, kCm730Registers};
const ControlTable kMx28{"MX-28", mx28::kModelNumber, mx28::kTableLength, kMx28Registers};
const ControlTable kFsr{"FSR", fsr::kModelNumber, fsr::kTableLength, kFsrRegisters};

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::toupper(static_cast<unsigned char>(a[i])) != std::toupper(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace

const Register* ControlTable::at(std::uint8_t address) const {
  for (const auto& r : registers)
    if (address >= r.address && address < r.address + r.size) return &r;
  return nullptr;
}

const Register* ControlTable::find(std::string_view name) const {
  for (const auto& r : registers)
    if (iequals(r.name, name)) return &r;
  return nullptr;
}

const ControlTable& cm730_table() { return kCm730; }
const ControlTable& mx28_table() { return kMx28; }
const ControlTable& fsr_table() { return kFsr; }

const ControlTable* table_for_model(std::uint16_t model_number) {
  switch (model_number) {
    case cm730::kModelNumber: return &kCm730;
    case mx28::kModelNumber: return &kMx28;
    case fsr::kModelNumber: return &kFsr;
    default: return nullptr;
  }
}

std::string_view model_name(std::uint16_t model_number) {
  const auto* t = table_for_model(model_number);
  return t ? t->device : std::string_view{"unknown"};
}

}  // namespace darwin::protocols
