#pragma once
// CM730 sub-controller, firmware 0x13 (model 0x7300) at ID 200, byte for byte per the firmware source
// (docs/dynamixel-cm730-mx28.md §1.4, §1.6, §3; summary docs/hardware.md):
//
//  * Table 0..89 with the ROM-image defaults; LED head green / eye blue at boot.
//  * DXL_POWER (24) switches the servo rail (callback to the bus); 0 at boot and after RESET.
//  * BUTTON, GYRO_*, ACCEL_*, VOLTAGE refreshed from the plant; gyro/accel as 10-bit counts through
//    protocols::body_to_cm730_counts. The gyro scale and the ACCEL_Z sign are UNCONFIRMED (§3.2, §10.1-2)
//    and therefore options (Cm730Options::imu), as are the channels' zero counts (default 512).
//  * ADC channels 1..15 (51..79, mics at 51 and 67): constant mid-scale, or uniform noise around it.
//  * WRITE / SYNC_WRITE slice: rejected whole with 0x08 when it touches a read-only or unknown byte,
//    starts on the high byte or ends on the low byte of a word, leaves a byte's range, or runs past 89.
//  * READ: no range check; bytes past the table read 0 (at most 253 bytes: LENGTH must fit a byte).
//  * REG_WRITE / ACTION are not implemented by this firmware: instruction error 0x40 (rules of §1.4).
//  * RESET (0x06) and DIGITAL_RESET (0x07): status first, then an MCU reset (table re-initialised from
//    ROM, DXL power off). SYSTEM_READ/WRITE (0x0C/0x0D) and SYNC_REG_WRITE (0x84) are not emulated (0x40).
//  * Bad checksum: a corrupt PING gets nothing; anything else 0x10 under the §1.4 rules.
//  * Broadcast PING: answered after (own ID) ms.
//  * BAUD_RATE reconfigures both UARTs at once (the bus reports the new host rate).
#include <array>
#include <cstdint>
#include <functional>
#include <random>

#include "darwin/protocols/units.hpp"
#include "darwin/sim/bus/device.hpp"
#include "darwin/sim/plant.hpp"

namespace darwin::sim {

struct Cm730Options {
  protocols::ImuConvention imu{};  // gyro dps/count and ACCEL_Z sign: UNCONFIRMED, see §3.2
  // The sensors' zero in counts, channels X, Y, Z: what GYRO_* read at rest and ACCEL_* at 0 g. 512
  // is the nominal zero; a real unit's sits a few counts off (sensor bias), which `dxl imu-calibrate`
  // measures. Fractions are a bias below one count (the reading is rounded after adding it).
  std::array<double, 3> gyro_zero{512.0, 512.0, 512.0};
  std::array<double, 3> accel_zero{512.0, 512.0, 512.0};
  std::uint16_t adc_level = 512;   // every ADC / mic channel reads this (10-bit)
  std::uint16_t adc_noise = 0;     // > 0: uniform noise of +-adc_noise counts, drawn at every read
  std::uint64_t noise_seed = 1;
};

class Cm730 final : public Device {
 public:
  using PowerSwitch = std::function<void(bool on)>;
  Cm730(const Plant& plant, PowerSwitch power, const Cm730Options& options = {});

  bool on_servo_rail() const override { return false; }
  bool handle(const InstructionPacket& packet, StatusReply& reply) override;
  bool handle_corrupt(const InstructionPacket& packet, StatusReply& reply) override;
  bool bulk_read(std::uint8_t address, std::uint8_t length, StatusReply& reply) override;

  bool dxl_power() const;
  // Fault injection / power failure: the rail drops, DXL_POWER reads 0 (the host may switch it on again).
  void cut_dxl_power();
  // Start-up shortcut (StartState): DXL_POWER = 1 as if the host had written it.
  void power_on_at_start();
  // Refreshes button, IMU and voltage from the plant (the bus calls it after every plant step).
  void update_from_plant();
  std::uint16_t head_led() const;
  std::uint16_t eye_led() const;
  std::uint8_t panel_leds() const;
  std::uint32_t host_bps() const;

 private:
  void boot();  // ROM image, DXL power off
  void refresh_adc();
  std::uint8_t write(std::uint8_t address, std::span<const std::uint8_t> data);
  void read(std::uint8_t address, std::uint8_t length, StatusReply& reply);

  const Plant& plant_;
  PowerSwitch power_;
  Cm730Options options_;
  std::mt19937_64 rng_;
};

}  // namespace darwin::sim
