#pragma once
// Dynamixel protocol 1.0 packets (reference: dynamixel-cm730-mx28.md §1-2).
// Encoders append to a caller-owned buffer so a control loop can reuse one vector and never allocate
// after warm-up. Decoders take a parsed Frame (see stream_parser.hpp) and return views into it.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace darwin::protocols {

using Bytes = std::vector<std::uint8_t>;

inline constexpr std::uint8_t kHeaderByte = 0xFF;
inline constexpr std::uint8_t kBroadcastId = 0xFE;
inline constexpr std::uint8_t kMaxDeviceId = 0xFD;
inline constexpr std::size_t kHeaderSize = 4;        // FF FF ID LENGTH
inline constexpr std::size_t kMinPacketSize = 6;     // FF FF ID LENGTH INSTR/ERR CHK
inline constexpr std::size_t kMaxParams = 253;       // LENGTH is one byte and counts instr + checksum

enum class Instruction : std::uint8_t {
  Ping = 0x01,
  Read = 0x02,
  Write = 0x03,
  RegWrite = 0x04,
  Action = 0x05,
  Reset = 0x06,
  SyncWrite = 0x83,
  BulkRead = 0x92,
};

// Returns the instruction's name, or "UNKNOWN(0xNN)".
std::string instruction_name(std::uint8_t code);
bool is_known_instruction(std::uint8_t code);

// Status ERROR byte bits; the same layout is used by Alarm LED (17) and Alarm Shutdown (18).
namespace error_bit {
inline constexpr std::uint8_t kInputVoltage = 0x01;
inline constexpr std::uint8_t kAngleLimit = 0x02;
inline constexpr std::uint8_t kOverheating = 0x04;
inline constexpr std::uint8_t kRange = 0x08;
inline constexpr std::uint8_t kChecksum = 0x10;
inline constexpr std::uint8_t kOverload = 0x20;
inline constexpr std::uint8_t kInstruction = 0x40;
}  // namespace error_bit

struct ErrorFlags {
  bool input_voltage = false, angle_limit = false, overheating = false, range = false;
  bool checksum = false, overload = false, instruction = false;
  bool reserved_bit7 = false;  // never set by a conforming device

  static ErrorFlags decode(std::uint8_t byte);
  std::uint8_t encode() const;
  bool any() const { return encode() != 0; }
};

// "overload|range", or "none".
std::string describe_error(std::uint8_t error_byte);

enum class EncodeStatus : std::uint8_t { Ok, InvalidId, TooManyParams, InvalidArgument };
const char* to_string(EncodeStatus status);

// Checksum over ID, LENGTH, INSTRUCTION/ERROR and parameters: ~(sum) & 0xFF.
std::uint8_t checksum(std::span<const std::uint8_t> id_to_last_param);

// Generic framed packet (instruction or status; the byte after LENGTH is the instruction or error).
EncodeStatus encode_packet(Bytes& out, std::uint8_t id, std::uint8_t code,
                           std::span<const std::uint8_t> params);

EncodeStatus encode_ping(Bytes& out, std::uint8_t id);
EncodeStatus encode_read(Bytes& out, std::uint8_t id, std::uint8_t address, std::uint8_t length);
EncodeStatus encode_write(Bytes& out, std::uint8_t id, std::uint8_t address,
                          std::span<const std::uint8_t> data);
EncodeStatus encode_reg_write(Bytes& out, std::uint8_t id, std::uint8_t address,
                              std::span<const std::uint8_t> data);
EncodeStatus encode_action(Bytes& out, std::uint8_t id = kBroadcastId);
EncodeStatus encode_reset(Bytes& out, std::uint8_t id);

// SYNC_WRITE to broadcast: `data` holds ids.size() consecutive slices of `bytes_per_device` bytes.
EncodeStatus encode_sync_write(Bytes& out, std::uint8_t address, std::uint8_t bytes_per_device,
                               std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data);

struct BulkReadEntry {
  std::uint8_t id = 0;
  std::uint8_t address = 0;
  std::uint8_t length = 0;
  bool operator==(const BulkReadEntry&) const = default;
};
// Wire order per entry is LENGTH, ID, ADDRESS after a leading 0x00 (§2.1).
EncodeStatus encode_bulk_read(Bytes& out, std::span<const BulkReadEntry> entries);

EncodeStatus encode_status(Bytes& out, std::uint8_t id, std::uint8_t error,
                           std::span<const std::uint8_t> data = {});

// A complete, checksum-verified packet as found by the StreamParser. Views point into the parser's
// buffer and stay valid until the parser is fed or advanced again.
struct Frame {
  std::uint8_t id = 0;
  std::uint8_t code = 0;  // instruction (host -> device) or error byte (device -> host)
  std::span<const std::uint8_t> params;
  std::span<const std::uint8_t> raw;  // the whole packet, header to checksum
};

// Typed views of instruction parameters. Each returns nullopt when the parameter layout is wrong.
struct ReadRequest {
  std::uint8_t address = 0, length = 0;
};
struct WriteRequest {
  std::uint8_t address = 0;
  std::span<const std::uint8_t> data;
};
struct SyncWriteRequest {
  std::uint8_t address = 0, bytes_per_device = 0;
  std::span<const std::uint8_t> slices;  // (1 + bytes_per_device) bytes per device: ID, data...
  std::size_t device_count() const { return slices.size() / (bytes_per_device + 1u); }
  // The data slice for `id`, or nullopt if `id` is not in the list.
  std::optional<std::span<const std::uint8_t>> slice_for(std::uint8_t id) const;
};
std::optional<ReadRequest> parse_read(const Frame& frame);
std::optional<WriteRequest> parse_write(const Frame& frame);  // WRITE and REG_WRITE
std::optional<SyncWriteRequest> parse_sync_write(const Frame& frame);
// Returns false on a malformed parameter list; duplicate IDs keep only their first entry (§2.1).
bool parse_bulk_read(const Frame& frame, std::vector<BulkReadEntry>& entries);

// Little-endian words, as every 2-byte item of the control tables.
inline std::uint16_t read_word(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
inline void write_word(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}

// "FF FF 01 02 00 FC"
std::string to_hex(std::span<const std::uint8_t> bytes);

}  // namespace darwin::protocols
