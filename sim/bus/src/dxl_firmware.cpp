#include "darwin/sim/bus/dxl_firmware.hpp"

#include <algorithm>
#include <array>
#include <cstring>

namespace darwin::sim {

namespace p = darwin::protocols;

const char* to_string(ChecksumPolicy policy) {
  switch (policy) {
    case ChecksumPolicy::Reply: return "reply";
    case ChecksumPolicy::LikeCm730: return "like-cm730";
    case ChecksumPolicy::Silent: return "silent";
  }
  return "?";
}

std::optional<ChecksumPolicy> parse_checksum_policy(std::string_view text) {
  if (text == "reply") return ChecksumPolicy::Reply;
  if (text == "like-cm730") return ChecksumPolicy::LikeCm730;
  if (text == "silent") return ChecksumPolicy::Silent;
  return std::nullopt;
}

namespace {
std::uint8_t address_of(const p::ControlTable& table, std::string_view name) {
  const p::Register* reg = table.find(name);
  return reg ? reg->address : 0;
}
constexpr auto kPing = static_cast<std::uint8_t>(p::Instruction::Ping);
constexpr auto kRead = static_cast<std::uint8_t>(p::Instruction::Read);
constexpr auto kWrite = static_cast<std::uint8_t>(p::Instruction::Write);
constexpr auto kRegWrite = static_cast<std::uint8_t>(p::Instruction::RegWrite);
constexpr auto kAction = static_cast<std::uint8_t>(p::Instruction::Action);
constexpr auto kReset = static_cast<std::uint8_t>(p::Instruction::Reset);
constexpr auto kSyncWrite = static_cast<std::uint8_t>(p::Instruction::SyncWrite);
}  // namespace

DxlFirmware::DxlFirmware(const p::ControlTable& table, const DxlOptions& options)
    : Device(table), options_(options) {
  registered_addr_ = address_of(table, "REGISTERED");
  lock_addr_ = address_of(table, "LOCK");
}

bool DxlFirmware::locked() const { return lock_addr_ && mem_[lock_addr_] != 0; }

void DxlFirmware::set_powered(bool on) {
  if (on == powered_) return;
  powered_ = on;
  if (on) {
    load_power_on_ram();
    pending_.reset();
    on_power_up();
  } else {
    pending_.reset();
    on_power_down();
  }
}

void DxlFirmware::load_factory_eeprom() {
  const std::uint8_t id_now = id(), baud_now = baud_register();
  load_defaults(/*eeprom=*/true, /*ram=*/false);
  if (options_.reset_keeps_id_and_baud) {
    mem_[p::common::kId] = id_now;
    mem_[p::common::kBaudRate] = baud_now;
  }
}

void DxlFirmware::load_power_on_ram() {
  load_defaults(/*eeprom=*/false, /*ram=*/true);
  if (registered_addr_) mem_[registered_addr_] = 0;
  if (lock_addr_) mem_[lock_addr_] = 0;
}

void DxlFirmware::factory_reset() {
  load_factory_eeprom();
  load_power_on_ram();
  pending_.reset();
  on_power_up();
}

std::uint8_t DxlFirmware::before_store(std::uint8_t, std::span<std::uint8_t>) { return 0; }
void DxlFirmware::after_store(std::uint8_t, std::uint8_t) {}

std::uint8_t DxlFirmware::write(std::uint8_t address, std::span<const std::uint8_t> data) {
  const auto rule = options_.allow_partial_word_writes ? WordRule::PartialWords : WordRule::WholeWords;
  if (const std::uint8_t err = validate_write(address, data, rule, locked())) return err;
  // LOCK can only be cleared by a power cycle: writing 0 over a set LOCK is refused.
  if (locked() && lock_addr_ >= address && lock_addr_ < address + data.size() &&
      data[lock_addr_ - address] == 0)
    return p::error_bit::kRange;
  std::array<std::uint8_t, 256> buf{};
  std::copy(data.begin(), data.end(), buf.begin());
  const auto bytes = std::span(buf).first(data.size());
  const std::uint8_t extra = before_store(address, bytes);
  std::memcpy(mem_.data() + address, buf.data(), data.size());
  after_store(address, static_cast<std::uint8_t>(data.size()));
  return extra;
}

bool DxlFirmware::handle(const InstructionPacket& packet, StatusReply& reply) {
  const bool bc = packet.broadcast();
  const std::uint8_t instr = packet.instruction;
  const auto frame = packet.frame();
  std::uint8_t err = 0;
  switch (instr) {
    case kPing:
      if (bc && !options_.answer_broadcast_ping) return false;
      break;
    case kRead: {
      const auto req = p::parse_read(frame);
      if (!req) {
        err = p::error_bit::kInstruction;
      } else if (static_cast<std::size_t>(req->address) + req->length > table_->length) {
        err = p::error_bit::kRange;
      } else {
        read_memory(req->address, req->length, reply.data);
      }
      break;
    }
    case kWrite: {
      const auto req = p::parse_write(frame);
      err = req ? write(req->address, req->data) : p::error_bit::kInstruction;
      break;
    }
    case kRegWrite: {
      const auto req = p::parse_write(frame);
      if (!req) {
        err = p::error_bit::kInstruction;
        break;
      }
      const auto rule = options_.allow_partial_word_writes ? WordRule::PartialWords : WordRule::WholeWords;
      err = validate_write(req->address, req->data, rule, locked());
      if (!err) {
        pending_ = Pending{req->address, p::Bytes(req->data.begin(), req->data.end())};
        if (registered_addr_) mem_[registered_addr_] = 1;
      }
      break;
    }
    case kAction:
      if (pending_) {
        const Pending job = std::move(*pending_);
        pending_.reset();
        if (registered_addr_) mem_[registered_addr_] = 0;
        err = write(job.address, job.data);
      } else {
        err = p::error_bit::kInstruction;  // ACTION without REG_WRITE
      }
      break;
    case kReset: {
      // Plain status first (with the values in force before the reset), then factory defaults.
      const bool allowed = status_allowed(instr, bc, return_level());
      reply.id = id();
      reply.error = condition_bits();
      factory_reset();
      return allowed;
    }
    case kSyncWrite: {
      const auto req = p::parse_sync_write(frame);
      if (!req) {
        err = p::error_bit::kInstruction;
        break;
      }
      const auto slice = req->slice_for(id());
      if (!slice) return false;  // not in the list: nothing to do, nothing to say
      err = write(req->address, *slice);
      break;
    }
    default:
      err = p::error_bit::kInstruction;
      break;
  }
  // The reply goes out after execution, so a WRITE to ID / RETURN_LEVEL answers with the new values.
  if (!status_allowed(instr, bc, return_level())) {
    reply.clear();
    return false;
  }
  reply.error = static_cast<std::uint8_t>(err | condition_bits());
  return true;
}

bool DxlFirmware::handle_corrupt(const InstructionPacket& packet, StatusReply& reply) {
  const bool ping = packet.instruction == kPing;
  switch (options_.checksum) {
    case ChecksumPolicy::Silent: return false;
    case ChecksumPolicy::LikeCm730:
      if (ping) return false;
      break;
    case ChecksumPolicy::Reply: break;
  }
  if (ping && packet.broadcast() && !options_.answer_broadcast_ping) return false;
  if (!status_allowed(packet.instruction, packet.broadcast(), return_level())) return false;
  reply.error = static_cast<std::uint8_t>(p::error_bit::kChecksum | condition_bits());
  return true;
}

bool DxlFirmware::bulk_read(std::uint8_t address, std::uint8_t length, StatusReply& reply) {
  if (return_level() < 1) return false;  // answered like a unicast READ
  if (static_cast<std::size_t>(address) + length > table_->length)
    reply.error = p::error_bit::kRange;
  else
    read_memory(address, length, reply.data);
  reply.error = static_cast<std::uint8_t>(reply.error | condition_bits());
  return true;
}

}  // namespace darwin::sim
