#pragma once
// Base of every emulated bus device: a control table (from protocols/) held in RAM, plus the helpers
// all three firmwares share (reply rules of §1.4, WRITE validation of §1.6). Each firmware's own rules
// live in its subclass: Cm730 (cm730.hpp), DxlFirmware -> Mx28 / FsrBoard (dxl_firmware.hpp, mx28.hpp,
// fsr.hpp). Reference: docs/dynamixel-cm730-mx28.md.
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"

namespace darwin::sim {

// Time on the wire, as given by the caller of Bus::receive (any epoch, monotonic).
using BusTime = std::chrono::nanoseconds;

// Instruction codes the CM730 firmware knows besides the protocol-1.0 set (CMFW dynamixel.h).
inline constexpr std::uint8_t kInstDigitalReset = 0x07;

// A packet as the firmware's receive state machine delivers it: complete (LENGTH + 4 bytes), with the
// checksum either verified or known to be wrong.
struct InstructionPacket {
  std::uint8_t id = 0;
  std::uint8_t length = 0;
  std::uint8_t instruction = 0;
  std::span<const std::uint8_t> params;
  std::span<const std::uint8_t> raw;  // header to checksum
  bool checksum_ok = true;

  bool broadcast() const { return id == protocols::kBroadcastId; }
  protocols::Frame frame() const { return {id, instruction, params, raw}; }
};

// One status packet a device decided to send (the bus frames, times and fault-injects it).
struct StatusReply {
  std::optional<std::uint8_t> id;  // sender ID if not the device's current one (RESET: the old ID)
  std::uint8_t error = 0;
  protocols::Bytes data;     // READ data; empty otherwise
  BusTime extra_delay{0};    // firmware wait before sending (CM730 broadcast PING: ID ms)
  void clear() {
    id.reset();
    error = 0;
    data.clear();
    extra_delay = BusTime{0};
  }
};

// §1.4: PING is always answered (broadcast handled by each firmware); READ needs level >= 1; every
// other instruction level 2; nothing but PING is answered for broadcast.
bool status_allowed(std::uint8_t instruction, bool broadcast, std::uint8_t return_level);

class Device {
 public:
  explicit Device(const protocols::ControlTable& table);
  virtual ~Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  const protocols::ControlTable& table() const { return *table_; }
  std::uint8_t id() const { return mem_[protocols::common::kId]; }
  std::uint8_t return_level() const { return mem_[protocols::common::kReturnLevel]; }
  std::uint8_t return_delay_register() const { return mem_[protocols::common::kReturnDelayTime]; }
  BusTime return_delay() const { return std::chrono::microseconds(2 * return_delay_register()); }
  std::uint8_t baud_register() const { return mem_[protocols::common::kBaudRate]; }

  // False while the device can neither hear nor talk (servo rail off). Baud matching is the bus's job.
  virtual bool online() const { return true; }
  // True for devices behind the CM730 on the Dynamixel TTL bus (powered by DXL_POWER).
  virtual bool on_servo_rail() const { return true; }

  // A checksum-verified packet addressed to id() or broadcast (never BULK_READ: the bus runs that).
  // Returns true and fills `reply` when the firmware sends a status packet.
  virtual bool handle(const InstructionPacket& packet, StatusReply& reply) = 0;
  // A complete packet whose checksum failed, addressed to id() or broadcast.
  virtual bool handle_corrupt(const InstructionPacket& packet, StatusReply& reply) = 0;
  // This device's entry of a BULK_READ, at its turn in the chain: answer like READ(address, length).
  virtual bool bulk_read(std::uint8_t address, std::uint8_t length, StatusReply& reply) = 0;

  // Raw RAM access for tests and tools: no firmware rules, no side effects.
  std::uint8_t peek(std::uint8_t address) const { return mem_[address]; }
  std::uint16_t peek_word(std::uint8_t address) const;
  void poke(std::uint8_t address, std::uint8_t value) { mem_[address] = value; }
  void poke_word(std::uint8_t address, std::uint16_t value);

 protected:
  enum class WordRule : std::uint8_t {
    WholeWords,    // CM730 (CMFW): a write may not start on the high byte or end on the low byte of a word
    PartialWords,  // half a word may be written; the other byte keeps its value for the range check
  };
  // §1.6: 0 when the whole write is acceptable, protocols::error_bit::kRange otherwise. Rejected: any
  // byte beyond the table, any byte without a writable register (read-only, reserved or unknown),
  // EEPROM bytes while `eeprom_locked`, half words under WholeWords, any item outside its [min,max].
  std::uint8_t validate_write(std::uint8_t address, std::span<const std::uint8_t> data, WordRule rule,
                              bool eeprom_locked) const;
  // Copies `length` bytes from `address` into `out` (bytes past the 256-byte RAM read as 0).
  void read_memory(std::uint8_t address, std::uint8_t length, protocols::Bytes& out) const;
  // Every register with a default gets it (area filter optional).
  void load_defaults(bool eeprom, bool ram);

  // table_->at(address) without its linear search (validate_write runs per byte range of every write).
  const protocols::Register* register_at(std::uint8_t address) const {
    return reg_index_[address] ? &table_->registers[reg_index_[address] - 1] : nullptr;
  }

  const protocols::ControlTable* table_;
  std::array<std::uint8_t, 256> mem_{};

 private:
  std::array<std::uint16_t, 256> reg_index_{};  // 1 + index into table_->registers, 0 = no register
};

}  // namespace darwin::sim
