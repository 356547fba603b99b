#include "darwin/sim/bus/device.hpp"

#include <algorithm>

namespace darwin::sim {

namespace p = darwin::protocols;

bool status_allowed(std::uint8_t instruction, bool broadcast, std::uint8_t return_level) {
  if (instruction == static_cast<std::uint8_t>(p::Instruction::Ping)) return true;
  if (broadcast) return false;
  if (instruction == static_cast<std::uint8_t>(p::Instruction::Read)) return return_level >= 1;
  return return_level >= 2;
}

Device::Device(const p::ControlTable& table) : table_(&table) {
  // Same answer as ControlTable::at: the first register (in table order) that holds the address.
  for (std::size_t i = table.registers.size(); i-- > 0;) {
    const p::Register& r = table.registers[i];
    for (std::size_t a = r.address; a < static_cast<std::size_t>(r.address) + r.size && a < reg_index_.size(); ++a)
      reg_index_[a] = static_cast<std::uint16_t>(i + 1);
  }
}

std::uint16_t Device::peek_word(std::uint8_t address) const {
  return static_cast<std::uint16_t>(mem_[address] | (mem_[static_cast<std::uint8_t>(address + 1)] << 8));
}

void Device::poke_word(std::uint8_t address, std::uint16_t value) {
  mem_[address] = static_cast<std::uint8_t>(value & 0xFF);
  mem_[static_cast<std::uint8_t>(address + 1)] = static_cast<std::uint8_t>(value >> 8);
}

std::uint8_t Device::validate_write(std::uint8_t address, std::span<const std::uint8_t> data, WordRule rule,
                                    bool eeprom_locked) const {
  const std::size_t end = static_cast<std::size_t>(address) + data.size();
  if (data.empty() || end > table_->length) return p::error_bit::kRange;
  for (std::size_t a = address; a < end;) {
    const p::Register* reg = register_at(static_cast<std::uint8_t>(a));
    if (!reg || reg->access != p::Access::ReadWrite) return p::error_bit::kRange;
    if (eeprom_locked && reg->area == p::Area::Eeprom) return p::error_bit::kRange;
    const std::size_t reg_end = static_cast<std::size_t>(reg->address) + reg->size;
    const bool covers_start = a == reg->address;
    const bool covers_end = end >= reg_end;
    if (reg->size == 2 && rule == WordRule::WholeWords && (!covers_start || !covers_end))
      return p::error_bit::kRange;
    // Resulting value of the item: new bytes where written, old bytes elsewhere.
    std::uint16_t value = 0;
    for (std::size_t b = reg->address; b < reg_end; ++b) {
      const std::uint8_t byte = (b >= address && b < end) ? data[b - address] : mem_[b];
      value = static_cast<std::uint16_t>(value | (byte << (8 * (b - reg->address))));
    }
    if (value < reg->min || value > reg->max) return p::error_bit::kRange;
    a = reg_end;
  }
  return 0;
}

void Device::read_memory(std::uint8_t address, std::uint8_t length, p::Bytes& out) const {
  for (std::size_t i = 0; i < length; ++i) {
    const std::size_t a = static_cast<std::size_t>(address) + i;
    out.push_back(a < mem_.size() ? mem_[a] : 0);
  }
}

void Device::load_defaults(bool eeprom, bool ram) {
  for (const auto& reg : table_->registers) {
    if (!reg.has_default) continue;
    const bool is_eeprom = reg.area == p::Area::Eeprom;
    if ((is_eeprom && !eeprom) || (!is_eeprom && !ram)) continue;
    if (reg.size == 2)
      poke_word(reg.address, reg.default_value);
    else
      mem_[reg.address] = static_cast<std::uint8_t>(reg.default_value);
  }
}

}  // namespace darwin::sim
