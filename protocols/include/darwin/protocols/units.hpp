#pragma once
// Conversions between the counts on the wire and SI units. Inside the project everything is SI and
// radians; these functions are the only place counts become physics and back.
//
// Servo angle: this project uses the exact 4096 counts per revolution, centre 2048 (the MX-28's
// AS5045 encoder). ROBOTIS' framework instead uses 0.088 deg/count one way and 11.378 counts/deg the
// other (0.12 % off, truncating); the *_robotis functions reproduce that where bit-exact
// compatibility with the framework's motion files and limit tables matters (dynamixel-cm730-mx28.md §4.1).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace darwin::protocols {

inline constexpr double kStandardGravity = 9.80665;

// ---- servo position ---------------------------------------------------------------------------
inline constexpr int kServoCenter = 2048;
inline constexpr int kServoCountsPerRev = 4096;
inline constexpr int kServoMaxCount = 4095;
inline constexpr double kRadPerServoCount = 2.0 * std::numbers::pi / kServoCountsPerRev;

inline double servo_counts_to_radians(int counts) { return (counts - kServoCenter) * kRadPerServoCount; }
// Nearest count, clamped to 0..4095.
inline std::uint16_t radians_to_servo_counts(double rad) {
  const long c = std::lround(rad / kRadPerServoCount) + kServoCenter;
  return static_cast<std::uint16_t>(std::clamp<long>(c, 0, kServoMaxCount));
}
// ROBOTIS framework conversions (MX28.h): value -> deg 0.088, deg -> value trunc(a*11.378) + 2048.
inline double servo_counts_to_degrees_robotis(int counts) { return (counts - kServoCenter) * 0.088; }
inline int degrees_to_servo_counts_robotis(double deg) { return static_cast<int>(deg * 11.378) + kServoCenter; }

// ---- speed and load (bit 10 = direction: set = CW = negative) ----------------------------------
inline constexpr double kRpmPerSpeedUnit = 0.114;
inline constexpr double kRadPerSecPerSpeedUnit = kRpmPerSpeedUnit * 2.0 * std::numbers::pi / 60.0;
inline constexpr std::uint16_t kDirectionBit = 0x400;
inline constexpr std::uint16_t kMagnitudeMask = 0x3FF;

inline double present_speed_to_rad_per_s(std::uint16_t raw) {
  const double mag = (raw & kMagnitudeMask) * kRadPerSecPerSpeedUnit;
  return (raw & kDirectionBit) ? -mag : mag;
}
inline std::uint16_t rad_per_s_to_present_speed(double w) {
  const long mag = std::min<long>(std::lround(std::abs(w) / kRadPerSecPerSpeedUnit), kMagnitudeMask);
  return static_cast<std::uint16_t>(mag | (w < 0 && mag ? kDirectionBit : 0));
}
// MOVING_SPEED in joint mode: magnitude only, 0 means "no limit" (full speed).
inline double moving_speed_to_rad_per_s(std::uint16_t raw) { return (raw & kMagnitudeMask) * kRadPerSecPerSpeedUnit; }
inline std::uint16_t rad_per_s_to_moving_speed(double w) {
  return static_cast<std::uint16_t>(std::clamp<long>(std::lround(std::abs(w) / kRadPerSecPerSpeedUnit), 1, kMagnitudeMask));
}
// PRESENT_LOAD: 0.1 % of max torque, as a signed fraction -1..1 (positive = CCW).
inline double present_load_to_fraction(std::uint16_t raw) {
  const double mag = (raw & kMagnitudeMask) / 1000.0;
  return (raw & kDirectionBit) ? -mag : mag;
}
inline std::uint16_t fraction_to_present_load(double f) {
  const long mag = std::min<long>(std::lround(std::abs(f) * 1000.0), kMagnitudeMask);
  return static_cast<std::uint16_t>(mag | (f < 0 && mag ? kDirectionBit : 0));
}
// TORQUE_LIMIT / MAX_TORQUE: 0..1023 in 0.1 % steps (1023 = 100 %).
inline double torque_limit_to_fraction(std::uint16_t raw) { return std::min<std::uint16_t>(raw, 1023) / 1023.0; }

// ---- supply voltage (0.1 V) --------------------------------------------------------------------
inline double tenths_to_volts(std::uint8_t raw) { return raw / 10.0; }
inline std::uint8_t volts_to_tenths(double v) { return static_cast<std::uint8_t>(std::clamp<long>(std::lround(v * 10.0), 0, 255)); }

// ---- baud rate register ------------------------------------------------------------------------
// bps = 2,000,000 / (n + 1); MX-28 extras 250 = 2.25 M, 251 = 2.5 M, 252 = 3 M.
inline std::uint32_t baud_register_to_bps(std::uint8_t n) {
  switch (n) {
    case 250: return 2'250'000;
    case 251: return 2'500'000;
    case 252: return 3'000'000;
    default: return 2'000'000u / (n + 1u);
  }
}

// ---- CM730 accelerometer and gyro (§3.2) -------------------------------------------------------
inline constexpr int kImuCenter = 512;
inline constexpr int kImuMaxCount = 1023;
inline constexpr double kAccelCountsPerG = 128.0;  // LIS331DLH at ±4 g, raw16/64

inline double accel_counts_to_mps2(std::uint16_t c) { return (static_cast<int>(c) - kImuCenter) / kAccelCountsPerG * kStandardGravity; }
inline std::uint16_t mps2_to_accel_counts(double a) {
  return static_cast<std::uint16_t>(std::clamp<long>(std::lround(kImuCenter + a / kStandardGravity * kAccelCountsPerG), 0, kImuMaxCount));
}

// Gyro sensitivity is UNCONFIRMED; sources disagree (§3.2), so it is a parameter everywhere.
struct GyroScale {
  static constexpr double kFirmwareL3G4200D250dps = 0.448;  // CMFW register write: ±250 dps part, /64*5/4
  static constexpr double kOlderFirmware500dps = 0.896;     // commented-out ±500 dps set-up
  static constexpr double kWebotsBold = 3.125;              // Webots proto / Bold Hearts: ±1600 dps
  double dps_per_count = kFirmwareL3G4200D250dps;
};
inline double gyro_counts_to_rad_per_s(std::uint16_t c, GyroScale s = {}) {
  return (static_cast<int>(c) - kImuCenter) * s.dps_per_count * std::numbers::pi / 180.0;
}
inline std::uint16_t rad_per_s_to_gyro_counts(double w, GyroScale s = {}) {
  const double counts = w * 180.0 / std::numbers::pi / s.dps_per_count;
  return static_cast<std::uint16_t>(std::clamp<long>(std::lround(kImuCenter + counts), 0, kImuMaxCount));
}

// Axis convention of the CM730 channels relative to the robot body frame (x forward, y left, z up):
//   ACCEL_X = towards the right (-y), ACCEL_Y = forward (+x), ACCEL_Z = up (+z, sign UNCONFIRMED);
//   GYRO_X = about backward (-x), GYRO_Y = about right (-y), GYRO_Z = about up (+z).
struct ImuConvention {
  GyroScale gyro{};
  int accel_z_sign = +1;  // +1: ~640 counts when upright (Webots); set -1 if a real unit reads ~384
  // Per unit (dxl imu-calibrate measures them), in CM730 channel order X, Y, Z: the counts at zero
  // rate / zero g, and the accelerometer's counts per g (a magnitude; the Z sign is accel_z_sign).
  std::array<double, 3> gyro_zero{kImuCenter, kImuCenter, kImuCenter};
  std::array<double, 3> accel_zero{kImuCenter, kImuCenter, kImuCenter};
  std::array<double, 3> accel_counts_per_g{kAccelCountsPerG, kAccelCountsPerG, kAccelCountsPerG};
};
struct BodyVector {
  double x = 0, y = 0, z = 0;
};
struct Cm730ImuCounts {
  std::uint16_t gyro_x = kImuCenter, gyro_y = kImuCenter, gyro_z = kImuCenter;
  std::uint16_t accel_x = kImuCenter, accel_y = kImuCenter, accel_z = kImuCenter;
};
namespace detail {
inline std::uint16_t to_count(double zero, double counts) {
  return static_cast<std::uint16_t>(std::clamp<long>(std::lround(zero + counts), 0, kImuMaxCount));
}
}  // namespace detail
inline Cm730ImuCounts body_to_cm730_counts(const BodyVector& specific_force, const BodyVector& rate,
                                           const ImuConvention& conv = {}) {
  Cm730ImuCounts c;
  const auto& z = conv.accel_zero;
  const auto& k = conv.accel_counts_per_g;
  c.accel_x = detail::to_count(z[0], -specific_force.y / kStandardGravity * k[0]);
  c.accel_y = detail::to_count(z[1], specific_force.x / kStandardGravity * k[1]);
  c.accel_z = detail::to_count(z[2], conv.accel_z_sign * specific_force.z / kStandardGravity * k[2]);
  const double per_rad = 180.0 / std::numbers::pi / conv.gyro.dps_per_count;
  c.gyro_x = detail::to_count(conv.gyro_zero[0], -rate.x * per_rad);
  c.gyro_y = detail::to_count(conv.gyro_zero[1], -rate.y * per_rad);
  c.gyro_z = detail::to_count(conv.gyro_zero[2], rate.z * per_rad);
  return c;
}
inline void cm730_counts_to_body(const Cm730ImuCounts& c, BodyVector& specific_force, BodyVector& rate,
                                 const ImuConvention& conv = {}) {
  const auto& z = conv.accel_zero;
  const auto& k = conv.accel_counts_per_g;
  auto accel = [&](std::uint16_t count, int i) { return (count - z[i]) / k[i] * kStandardGravity; };
  specific_force = {accel(c.accel_y, 1), -accel(c.accel_x, 0), conv.accel_z_sign * accel(c.accel_z, 2)};
  const double rad_per_count = conv.gyro.dps_per_count * std::numbers::pi / 180.0;
  rate = {-(c.gyro_x - conv.gyro_zero[0]) * rad_per_count, -(c.gyro_y - conv.gyro_zero[1]) * rad_per_count,
          (c.gyro_z - conv.gyro_zero[2]) * rad_per_count};
}

// ---- FSR boards (§7) ---------------------------------------------------------------------------
inline std::uint16_t newtons_to_fsr(double n) { return static_cast<std::uint16_t>(std::clamp<long>(std::lround(n * 1000.0), 0, 65535)); }
inline double fsr_to_newtons(std::uint16_t raw) { return raw / 1000.0; }

}  // namespace darwin::protocols
