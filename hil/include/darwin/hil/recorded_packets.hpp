#pragma once
// The packets in a bus recording: each direction's chunks go through a protocols::StreamParser, so
// `dxl decode` and `dxl replay` see exactly what a host (robot → host) or a device (host → robot)
// would have made of the bytes. Bytes that are not a packet stay in the list as Undecodable or
// Incomplete items, never lost: every recorded byte is in exactly one item.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "darwin/hil/bus_recording.hpp"
#include "darwin/protocols/packet.hpp"
#include "darwin/protocols/stream_parser.hpp"

namespace darwin::hil {

struct RecordedPacket {
  enum class Kind : std::uint8_t {
    Packet,       // a checksum-verified packet: an instruction (host>) or a status (robot<)
    Undecodable,  // bytes the parser dropped (garbage, bad header, bad checksum); `reason` says which
    Incomplete,   // the start of a packet whose rest never came; `reason` says why it was given up
  };
  std::size_t number = 0;  // 1-based, in recording order: what decode prints and replay refers to
  std::size_t record = 0;  // index of the record that completed it
  std::int64_t t_ns = 0;   // that record's time
  Direction direction = Direction::HostToRobot;
  Kind kind = Kind::Packet;
  protocols::Bytes bytes;  // the packet, or the bytes that are not one
  std::string reason;      // Undecodable / Incomplete only

  // The parsed view of a Packet (id, instruction or error byte, parameters), pointing into `bytes`.
  protocols::Frame frame() const;
  // Takes id, code and the parameters' place from the parser's frame of these same bytes.
  void set_frame(const protocols::Frame& f);

 private:
  std::uint8_t id_ = 0, code_ = 0;
  std::size_t params_offset_ = 0, params_size_ = 0;
};

// A partial packet from the host is given up after this gap, as the CM730 firmware does
// (TIMEOUT_MILISEC); a partial reply is given up when the host sends again (it flushes its input first).
inline constexpr std::int64_t kInterByteTimeoutNs = 100'000'000;

// Parser limits per direction: status packets never come from the broadcast ID.
protocols::ParserLimits parser_limits(Direction d);

// One direction's StreamParser that hands back, with every packet and every drop, the bytes it
// covers: each byte fed comes back exactly once (split_packets, the tap's counts, the replay).
class PacketStream {
 public:
  explicit PacketStream(Direction d);

  struct Item {
    protocols::Bytes bytes;
    const protocols::Frame* frame = nullptr;   // a packet: the parser's view, valid in the callback only
    protocols::DropReason reason = {};         // not a packet: why the parser dropped the bytes
  };
  // Feeds `bytes`; `on_item` sees each packet or drop they complete, in stream order.
  void feed(std::span<const std::uint8_t> bytes, const std::function<void(Item&)>& on_item);
  // Gives up on a packet whose rest will not come: its bytes (empty when nothing was pending).
  protocols::Bytes give_up_partial();

 private:
  protocols::StreamParser parser_;
  protocols::Bytes pending_;  // fed, not yet handed back
};

std::vector<RecordedPacket> split_packets(const Recording& recording);

// One line for a listing: "PING id 200", "READ id 1 @36 PRESENT_POSITION len 2",
// "STATUS id 1 ok: 00 08 00 00 20 00", "undecodable 3 bytes (garbage before header): 00 12 34".
// Register names come from the DARwIn-OP bus map (200 CM730, 111/112 FSR, others MX-28).
std::string describe_packet(const RecordedPacket& packet);
// The register of device `id` at `address` in the DARwIn-OP bus map: "GYRO_Z", "GYRO_Z high" (the
// second byte of a word), or "" when there is none.
std::string register_label(std::uint8_t id, std::uint8_t address);

// Where the data of device `id`'s reply to `request` starts in its control table: the address of a
// READ addressed to `id`, or of `id`'s entry in a BULK_READ. nullopt for anything else.
std::optional<std::uint8_t> reply_start_address(const RecordedPacket& request, std::uint8_t id);

// "BULK_READ", "STATUS", "undecodable", "incomplete": the word describe_packet starts with.
std::string packet_kind_name(const RecordedPacket& packet);

}  // namespace darwin::hil
