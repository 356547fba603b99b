#include "darwin/protocols/packet.hpp"

#include <array>
#include <cstdio>

namespace darwin::protocols {

namespace {

struct InstructionInfo {
  std::uint8_t code;
  const char* name;
};
constexpr std::array<InstructionInfo, 8> kInstructions{{
    {0x01, "PING"}, {0x02, "READ"}, {0x03, "WRITE"}, {0x04, "REG_WRITE"},
    {0x05, "ACTION"}, {0x06, "RESET"}, {0x83, "SYNC_WRITE"}, {0x92, "BULK_READ"},
}};

struct ErrorBitName {
  std::uint8_t mask;
  const char* name;
};
constexpr std::array<ErrorBitName, 8> kErrorNames{{
    {error_bit::kInputVoltage, "input-voltage"},
    {error_bit::kAngleLimit, "angle-limit"},
    {error_bit::kOverheating, "overheating"},
    {error_bit::kRange, "range"},
    {error_bit::kChecksum, "checksum"},
    {error_bit::kOverload, "overload"},
    {error_bit::kInstruction, "instruction"},
    {0x80, "bit7"},
}};

}  // namespace

std::string instruction_name(std::uint8_t code) {
  for (const auto& info : kInstructions)
    if (info.code == code) return info.name;
  char buf[24];
  std::snprintf(buf, sizeof buf, "UNKNOWN(0x%02X)", code);
  return buf;
}

bool is_known_instruction(std::uint8_t code) {
  for (const auto& info : kInstructions)
    if (info.code == code) return true;
  return false;
}

ErrorFlags ErrorFlags::decode(std::uint8_t b) {
  ErrorFlags f;
  f.input_voltage = b & error_bit::kInputVoltage;
  f.angle_limit = b & error_bit::kAngleLimit;
  f.overheating = b & error_bit::kOverheating;
  f.range = b & error_bit::kRange;
  f.checksum = b & error_bit::kChecksum;
  f.overload = b & error_bit::kOverload;
  f.instruction = b & error_bit::kInstruction;
  f.reserved_bit7 = b & 0x80;
  return f;
}

std::uint8_t ErrorFlags::encode() const {
  std::uint8_t b = 0;
  if (input_voltage) b |= error_bit::kInputVoltage;
  if (angle_limit) b |= error_bit::kAngleLimit;
  if (overheating) b |= error_bit::kOverheating;
  if (range) b |= error_bit::kRange;
  if (checksum) b |= error_bit::kChecksum;
  if (overload) b |= error_bit::kOverload;
  if (instruction) b |= error_bit::kInstruction;
  if (reserved_bit7) b |= 0x80;
  return b;
}

std::string describe_error(std::uint8_t error_byte) {
  if (error_byte == 0) return "none";
  std::string out;
  for (const auto& e : kErrorNames) {
    if (!(error_byte & e.mask)) continue;
    if (!out.empty()) out += '|';
    out += e.name;
  }
  return out;
}

const char* to_string(EncodeStatus status) {
  switch (status) {
    case EncodeStatus::Ok: return "ok";
    case EncodeStatus::InvalidId: return "invalid ID (devices are 0..253, broadcast 254)";
    case EncodeStatus::TooManyParams: return "packet too long (LENGTH must fit one byte)";
    case EncodeStatus::InvalidArgument: return "invalid argument";
  }
  return "?";
}

std::uint8_t checksum(std::span<const std::uint8_t> bytes) {
  unsigned sum = 0;
  for (auto b : bytes) sum += b;
  return static_cast<std::uint8_t>(~sum & 0xFF);
}

EncodeStatus encode_packet(Bytes& out, std::uint8_t id, std::uint8_t code,
                           std::span<const std::uint8_t> params) {
  if (id > kBroadcastId) return EncodeStatus::InvalidId;
  if (params.size() > kMaxParams) return EncodeStatus::TooManyParams;
  const auto length = static_cast<std::uint8_t>(params.size() + 2);
  const std::size_t start = out.size();
  out.push_back(kHeaderByte);
  out.push_back(kHeaderByte);
  out.push_back(id);
  out.push_back(length);
  out.push_back(code);
  out.insert(out.end(), params.begin(), params.end());
  out.push_back(checksum(std::span(out).subspan(start + 2)));
  return EncodeStatus::Ok;
}

namespace {
// Builds "address, data..." without allocating for the common short case.
EncodeStatus encode_address_and_data(Bytes& out, std::uint8_t id, Instruction instruction,
                                     std::uint8_t address, std::span<const std::uint8_t> data) {
  if (id > kBroadcastId) return EncodeStatus::InvalidId;
  if (data.size() + 1 > kMaxParams) return EncodeStatus::TooManyParams;
  const std::size_t start = out.size();
  out.insert(out.end(), {kHeaderByte, kHeaderByte, id, static_cast<std::uint8_t>(data.size() + 3),
                         static_cast<std::uint8_t>(instruction), address});
  out.insert(out.end(), data.begin(), data.end());
  out.push_back(checksum(std::span(out).subspan(start + 2)));
  return EncodeStatus::Ok;
}
}  // namespace

EncodeStatus encode_ping(Bytes& out, std::uint8_t id) {
  return encode_packet(out, id, static_cast<std::uint8_t>(Instruction::Ping), {});
}

EncodeStatus encode_read(Bytes& out, std::uint8_t id, std::uint8_t address, std::uint8_t length) {
  const std::array<std::uint8_t, 2> params{address, length};
  return encode_packet(out, id, static_cast<std::uint8_t>(Instruction::Read), params);
}

EncodeStatus encode_write(Bytes& out, std::uint8_t id, std::uint8_t address,
                          std::span<const std::uint8_t> data) {
  if (data.empty()) return EncodeStatus::InvalidArgument;
  return encode_address_and_data(out, id, Instruction::Write, address, data);
}

EncodeStatus encode_reg_write(Bytes& out, std::uint8_t id, std::uint8_t address,
                              std::span<const std::uint8_t> data) {
  if (data.empty()) return EncodeStatus::InvalidArgument;
  return encode_address_and_data(out, id, Instruction::RegWrite, address, data);
}

EncodeStatus encode_action(Bytes& out, std::uint8_t id) {
  return encode_packet(out, id, static_cast<std::uint8_t>(Instruction::Action), {});
}

EncodeStatus encode_reset(Bytes& out, std::uint8_t id) {
  return encode_packet(out, id, static_cast<std::uint8_t>(Instruction::Reset), {});
}

EncodeStatus encode_sync_write(Bytes& out, std::uint8_t address, std::uint8_t bytes_per_device,
                               std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data) {
  if (bytes_per_device == 0 || ids.empty() || data.size() != ids.size() * bytes_per_device)
    return EncodeStatus::InvalidArgument;
  for (auto id : ids)
    if (id > kMaxDeviceId) return EncodeStatus::InvalidId;
  const std::size_t params = 2 + ids.size() * (bytes_per_device + 1u);
  if (params > kMaxParams) return EncodeStatus::TooManyParams;
  const std::size_t start = out.size();
  out.insert(out.end(), {kHeaderByte, kHeaderByte, kBroadcastId, static_cast<std::uint8_t>(params + 2),
                         static_cast<std::uint8_t>(Instruction::SyncWrite), address, bytes_per_device});
  for (std::size_t i = 0; i < ids.size(); ++i) {
    out.push_back(ids[i]);
    const auto slice = data.subspan(i * bytes_per_device, bytes_per_device);
    out.insert(out.end(), slice.begin(), slice.end());
  }
  out.push_back(checksum(std::span(out).subspan(start + 2)));
  return EncodeStatus::Ok;
}

EncodeStatus encode_bulk_read(Bytes& out, std::span<const BulkReadEntry> entries) {
  if (entries.empty()) return EncodeStatus::InvalidArgument;
  for (const auto& e : entries)
    if (e.id > kMaxDeviceId) return EncodeStatus::InvalidId;
  const std::size_t params = 1 + 3 * entries.size();
  if (params > kMaxParams) return EncodeStatus::TooManyParams;
  const std::size_t start = out.size();
  out.insert(out.end(), {kHeaderByte, kHeaderByte, kBroadcastId, static_cast<std::uint8_t>(params + 2),
                         static_cast<std::uint8_t>(Instruction::BulkRead), 0x00});
  for (const auto& e : entries) out.insert(out.end(), {e.length, e.id, e.address});
  out.push_back(checksum(std::span(out).subspan(start + 2)));
  return EncodeStatus::Ok;
}

EncodeStatus encode_status(Bytes& out, std::uint8_t id, std::uint8_t error,
                           std::span<const std::uint8_t> data) {
  if (id > kMaxDeviceId) return EncodeStatus::InvalidId;  // a status never comes from broadcast
  return encode_packet(out, id, error, data);
}

std::optional<std::span<const std::uint8_t>> SyncWriteRequest::slice_for(std::uint8_t id) const {
  const std::size_t stride = bytes_per_device + 1u;
  for (std::size_t off = 0; off + stride <= slices.size(); off += stride)
    if (slices[off] == id) return slices.subspan(off + 1, bytes_per_device);
  return std::nullopt;
}

std::optional<ReadRequest> parse_read(const Frame& frame) {
  if (frame.code != static_cast<std::uint8_t>(Instruction::Read) || frame.params.size() != 2)
    return std::nullopt;
  return ReadRequest{frame.params[0], frame.params[1]};
}

std::optional<WriteRequest> parse_write(const Frame& frame) {
  const bool is_write = frame.code == static_cast<std::uint8_t>(Instruction::Write) ||
                        frame.code == static_cast<std::uint8_t>(Instruction::RegWrite);
  if (!is_write || frame.params.size() < 2) return std::nullopt;
  return WriteRequest{frame.params[0], frame.params.subspan(1)};
}

std::optional<SyncWriteRequest> parse_sync_write(const Frame& frame) {
  if (frame.code != static_cast<std::uint8_t>(Instruction::SyncWrite) || frame.params.size() < 2)
    return std::nullopt;
  SyncWriteRequest req{frame.params[0], frame.params[1], frame.params.subspan(2)};
  if (req.bytes_per_device == 0 || req.slices.size() % (req.bytes_per_device + 1u) != 0)
    return std::nullopt;
  return req;
}

bool parse_bulk_read(const Frame& frame, std::vector<BulkReadEntry>& entries) {
  entries.clear();
  if (frame.code != static_cast<std::uint8_t>(Instruction::BulkRead) || frame.params.empty() ||
      (frame.params.size() - 1) % 3 != 0)
    return false;
  for (std::size_t off = 1; off + 3 <= frame.params.size(); off += 3) {
    const BulkReadEntry e{frame.params[off + 1], frame.params[off + 2], frame.params[off]};
    bool seen = false;
    for (const auto& prev : entries) seen = seen || prev.id == e.id;
    if (!seen) entries.push_back(e);
  }
  return true;
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  std::string out;
  out.reserve(bytes.size() * 3);
  char buf[4];
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::snprintf(buf, sizeof buf, i ? " %02X" : "%02X", bytes[i]);
    out += buf;
  }
  return out;
}

}  // namespace darwin::protocols
