#pragma once
// The instruction handling that MX-28 servos and FSR boards share (ROBOTIS servo-family firmware,
// protocol 1.0): PING, READ, WRITE, REG_WRITE/ACTION, RESET, SYNC_WRITE, LOCK, the reply rules of
// docs/dynamixel-cm730-mx28.md §1.4, and the behaviours no primary source pins down, made configurable
// (DxlOptions, all UNCONFIRMED).
// These devices sit on the servo rail: silent and deaf while the CM730's DXL_POWER is 0; every power-up
// restores their RAM (EEPROM persists, LOCK clears).
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "darwin/protocols/packet.hpp"
#include "darwin/sim/bus/device.hpp"

namespace darwin::sim {

// What a servo-family firmware does with a packet whose checksum is wrong (§1.6, UNCONFIRMED).
enum class ChecksumPolicy : std::uint8_t {
  Reply,       // status with 0x10 under the §1.4 rules, a corrupt PING included (e-manual reading)
  LikeCm730,   // as the CM730 firmware: corrupt PING silent, others 0x10 under the §1.4 rules
  Silent,      // no reply at all
};
const char* to_string(ChecksumPolicy policy);
std::optional<ChecksumPolicy> parse_checksum_policy(std::string_view text);  // reply|like-cm730|silent

struct DxlOptions {
  ChecksumPolicy checksum = ChecksumPolicy::Reply;
  // Broadcast PING: with 20 servos on one wire real replies would collide into garbage; the default
  // keeps them silent (only the CM730 answers, after 200 ms). true: each answers, serialised in ID order.
  bool answer_broadcast_ping = false;
  // false: whole-word rule of the CM730 firmware (a write may not split a 2-byte item).
  // true: half a word may be written and is range-checked together with the byte it keeps.
  bool allow_partial_word_writes = false;
  // RESET restores factory defaults including ID 1 and baud 34 (57,600 bps), so the device drops off
  // the 1 Mbps bus (true factory behaviour). true: keep ID and baud (convenient for tests).
  bool reset_keeps_id_and_baud = false;
};

class DxlFirmware : public Device {
 public:
  DxlFirmware(const protocols::ControlTable& table, const DxlOptions& options);

  bool online() const override { return powered_; }
  bool powered() const { return powered_; }
  // Servo rail switched by the CM730. Power-up: RAM defaults, LOCK 0, REGISTERED 0, then on_power_up().
  void set_powered(bool on);

  bool handle(const InstructionPacket& packet, StatusReply& reply) override;
  bool handle_corrupt(const InstructionPacket& packet, StatusReply& reply) override;
  bool bulk_read(std::uint8_t address, std::uint8_t length, StatusReply& reply) override;

  bool registered() const { return pending_.has_value(); }
  bool locked() const;
  const DxlOptions& options() const { return options_; }

 protected:
  // Error bits that are conditions, reported in every status packet (voltage, overheat, overload).
  virtual std::uint8_t condition_bits() const { return 0; }
  // Called after a WRITE / SYNC_WRITE slice / ACTION changed [address, address + length). Returns extra
  // error bits for the reply (MX-28: angle limit). `data` may be adjusted before it is stored (clamp).
  virtual std::uint8_t before_store(std::uint8_t address, std::span<std::uint8_t> data);
  virtual void after_store(std::uint8_t address, std::uint8_t length);
  virtual void on_power_up() {}
  // Factory EEPROM image (RESET). `keep_id_baud` per DxlOptions.
  virtual void load_factory_eeprom();
  // Brings every RAM register to its power-on value (table defaults; subclasses add derived ones).
  virtual void load_power_on_ram();
  virtual void on_power_down() {}

  // Validates and stores; returns the status error bits (0, range, angle limit...).
  std::uint8_t write(std::uint8_t address, std::span<const std::uint8_t> data);
  void factory_reset();

  DxlOptions options_;
  bool powered_ = false;
  std::uint8_t registered_addr_ = 0;  // REGISTERED and LOCK, looked up in the table by name
  std::uint8_t lock_addr_ = 0;

 private:
  struct Pending {
    std::uint8_t address = 0;
    protocols::Bytes data;
  };
  std::optional<Pending> pending_;
};

}  // namespace darwin::sim
