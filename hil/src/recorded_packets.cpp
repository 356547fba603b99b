#include "darwin/hil/recorded_packets.hpp"

#include <algorithm>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/darwin_ids.hpp"

namespace darwin::hil {

namespace proto = darwin::protocols;

namespace {

// Fed in pieces this small, a parser never holds more than two packets' worth: no overflow drops.
constexpr std::size_t kFeedPiece = 256;

// One direction of a recording: its stream, and the record that fed it last.
struct Stream {
  explicit Stream(Direction d) : direction(d), packets(d) {}
  Direction direction;
  PacketStream packets;
  std::size_t last_record = 0;
  std::int64_t last_t = 0;
  bool fed = false;
};

class Splitter {
 public:
  std::vector<RecordedPacket> out;

  void feed(Stream& s, std::span<const std::uint8_t> bytes, std::size_t record, std::int64_t t) {
    s.fed = true;
    s.last_record = record;
    s.last_t = t;
    s.packets.feed(bytes, [&](PacketStream::Item& item) {
      if (item.frame) {
        RecordedPacket p = make(s, RecordedPacket::Kind::Packet, std::move(item.bytes));
        p.set_frame(*item.frame);
        out.push_back(std::move(p));
        return;
      }
      // A damaged packet comes out as several drops in a row (bad checksum, then garbage): one item.
      if (!out.empty() && out.back().kind == RecordedPacket::Kind::Undecodable && out.back().direction == s.direction) {
        out.back().bytes.insert(out.back().bytes.end(), item.bytes.begin(), item.bytes.end());
        out.back().record = s.last_record;
        out.back().t_ns = s.last_t;
        return;
      }
      RecordedPacket p = make(s, RecordedPacket::Kind::Undecodable, std::move(item.bytes));
      p.reason = proto::to_string(item.reason);
      out.push_back(std::move(p));
    });
  }

  void give_up_partial(Stream& s, const char* why) {
    proto::Bytes rest = s.packets.give_up_partial();
    if (rest.empty()) return;
    RecordedPacket p = make(s, RecordedPacket::Kind::Incomplete, std::move(rest));
    p.reason = why;
    out.push_back(std::move(p));
  }

 private:
  static RecordedPacket make(const Stream& s, RecordedPacket::Kind kind, proto::Bytes bytes) {
    RecordedPacket p;
    p.record = s.last_record;
    p.t_ns = s.last_t;
    p.direction = s.direction;
    p.kind = kind;
    p.bytes = std::move(bytes);
    return p;
  }
};

const proto::ControlTable& table_for_id(std::uint8_t id) {
  if (id == proto::cm730::kId) return proto::cm730_table();
  if (id == proto::fsr::kRightFootId || id == proto::fsr::kLeftFootId) return proto::fsr_table();
  return proto::mx28_table();
}

// " NAME" when a register of the DARwIn-OP bus map starts at `address` of device `id`.
std::string register_name(std::uint8_t id, std::uint8_t address) {
  const proto::Register* reg = table_for_id(id).at(address);
  if (!reg || reg->address != address) return {};
  std::string text(" ");
  text += reg->name;
  return text;
}

bool is_instruction(const RecordedPacket& p, proto::Instruction i) {
  return p.kind == RecordedPacket::Kind::Packet && p.direction == Direction::HostToRobot &&
         p.frame().code == static_cast<std::uint8_t>(i);
}

std::string id_text(std::uint8_t id) {
  return "id " + std::to_string(id) + (id == proto::kBroadcastId ? " (broadcast)" : "");
}

std::string describe_instruction(const proto::Frame& f) {
  const std::string name = proto::instruction_name(f.code);
  const auto malformed = [&] {
    return name + " " + id_text(f.id) + " (malformed parameters: " + proto::to_hex(f.params) + ")";
  };
  switch (static_cast<proto::Instruction>(f.code)) {
    case proto::Instruction::Ping:
    case proto::Instruction::Action:
    case proto::Instruction::Reset:
      return name + " " + id_text(f.id) + (f.params.empty() ? "" : " params " + proto::to_hex(f.params));
    case proto::Instruction::Read: {
      const auto r = proto::parse_read(f);
      if (!r) return malformed();
      return name + " " + id_text(f.id) + " @" + std::to_string(r->address) + register_name(f.id, r->address) +
             " len " + std::to_string(r->length);
    }
    case proto::Instruction::Write:
    case proto::Instruction::RegWrite: {
      const auto w = proto::parse_write(f);
      if (!w) return malformed();
      return name + " " + id_text(f.id) + " @" + std::to_string(w->address) + register_name(f.id, w->address) + ": " +
             proto::to_hex(w->data);
    }
    case proto::Instruction::SyncWrite: {
      const auto s = proto::parse_sync_write(f);
      if (!s) return malformed();
      std::string text = name + " @" + std::to_string(s->address) + register_name(proto::kFirstServoId, s->address) +
                         ", " + std::to_string(s->bytes_per_device) + " bytes x " +
                         std::to_string(s->device_count()) + " devices:";
      const std::size_t stride = s->bytes_per_device + 1u;
      for (std::size_t k = 0; k + stride <= s->slices.size(); k += stride) {
        text += ' ';
        text += std::to_string(s->slices[k]) + "=[" + proto::to_hex(s->slices.subspan(k + 1, stride - 1)) + "]";
      }
      return text;
    }
    case proto::Instruction::BulkRead: {
      std::vector<proto::BulkReadEntry> entries;
      if (!proto::parse_bulk_read(f, entries)) return malformed();
      std::string text = name + " " + std::to_string(entries.size()) + " devices (ID@ADDR/LEN):";
      for (const auto& e : entries) {
        text += ' ';
        text += std::to_string(e.id) + "@" + std::to_string(e.address) + "/" + std::to_string(e.length);
      }
      return text;
    }
  }
  return name + " " + id_text(f.id) + (f.params.empty() ? "" : " params " + proto::to_hex(f.params));
}

std::string describe_status(const proto::Frame& f) {
  std::string text = "STATUS id " + std::to_string(f.id) +
                     (f.code ? " error " + proto::describe_error(f.code) : std::string(" ok"));
  if (!f.params.empty()) text += ": " + proto::to_hex(f.params);
  return text;
}

}  // namespace

void RecordedPacket::set_frame(const proto::Frame& f) {
  id_ = f.id;
  code_ = f.code;
  params_offset_ = static_cast<std::size_t>(f.params.data() - f.raw.data());
  params_size_ = f.params.size();
}

proto::Frame RecordedPacket::frame() const {
  proto::Frame f;
  if (kind != Kind::Packet) return f;
  f.id = id_;
  f.code = code_;
  f.raw = bytes;
  f.params = std::span<const std::uint8_t>(bytes).subspan(params_offset_, params_size_);
  return f;
}

proto::ParserLimits parser_limits(Direction d) {
  proto::ParserLimits limits;
  limits.allow_broadcast_id = d == Direction::HostToRobot;
  return limits;
}

PacketStream::PacketStream(Direction d) : parser_(parser_limits(d)) {}

void PacketStream::feed(std::span<const std::uint8_t> bytes, const std::function<void(Item&)>& on_item) {
  while (!bytes.empty()) {
    const auto piece = bytes.first(std::min(kFeedPiece, bytes.size()));
    bytes = bytes.subspan(piece.size());
    pending_.insert(pending_.end(), piece.begin(), piece.end());
    parser_.feed(piece);
    for (auto ev = parser_.next(); ev.kind != proto::ParseEvent::Kind::NeedMore; ev = parser_.next()) {
      // The parser's accounting is exact and in order: its events cover the oldest pending bytes.
      const bool packet = ev.kind == proto::ParseEvent::Kind::Frame;
      const std::size_t n = std::min(packet ? ev.frame.raw.size() : ev.dropped_bytes, pending_.size());
      Item item;
      item.bytes.assign(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
      pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
      if (packet) item.frame = &ev.frame;
      else item.reason = ev.reason;
      on_item(item);
    }
  }
}

proto::Bytes PacketStream::give_up_partial() {
  parser_.abandon_partial();  // everything still buffered: exactly the pending bytes
  proto::Bytes rest;
  rest.swap(pending_);
  return rest;
}

std::vector<RecordedPacket> split_packets(const Recording& recording) {
  Splitter split;
  Stream host(Direction::HostToRobot), robot(Direction::RobotToHost);
  for (std::size_t i = 0; i < recording.records.size(); ++i) {
    const Record& r = recording.records[i];
    if (r.direction == Direction::HostToRobot) {
      // The host flushes its input before it transmits: a reply still incomplete is never completed.
      split.give_up_partial(robot, "the host sent again before the rest came");
      if (host.fed && r.t_ns - host.last_t > kInterByteTimeoutNs)
        split.give_up_partial(host, "no more bytes within 100 ms (inter-byte timeout)");
      split.feed(host, r.bytes, i, r.t_ns);
    } else {
      split.feed(robot, r.bytes, i, r.t_ns);
    }
  }
  split.give_up_partial(host, "the recording ends here");
  split.give_up_partial(robot, "the recording ends here");
  for (std::size_t k = 0; k < split.out.size(); ++k) split.out[k].number = k + 1;
  return std::move(split.out);
}

std::string register_label(std::uint8_t id, std::uint8_t address) {
  const proto::Register* reg = table_for_id(id).at(address);
  if (!reg) return {};
  return std::string(reg->name) + (reg->address == address ? "" : " high");
}

std::optional<std::uint8_t> reply_start_address(const RecordedPacket& request, std::uint8_t id) {
  const proto::Frame f = request.frame();
  if (is_instruction(request, proto::Instruction::Read) && f.id == id) {
    if (const auto r = proto::parse_read(f)) return r->address;
  }
  if (is_instruction(request, proto::Instruction::BulkRead)) {
    std::vector<proto::BulkReadEntry> entries;
    if (proto::parse_bulk_read(f, entries))
      for (const auto& e : entries)
        if (e.id == id) return e.address;
  }
  return std::nullopt;
}

std::string packet_kind_name(const RecordedPacket& p) {
  switch (p.kind) {
    case RecordedPacket::Kind::Undecodable: return "undecodable";
    case RecordedPacket::Kind::Incomplete: return "incomplete";
    case RecordedPacket::Kind::Packet: break;
  }
  return p.direction == Direction::RobotToHost ? "STATUS" : proto::instruction_name(p.frame().code);
}

std::string describe_packet(const RecordedPacket& p) {
  switch (p.kind) {
    case RecordedPacket::Kind::Undecodable:
    case RecordedPacket::Kind::Incomplete:
      return packet_kind_name(p) + " " + std::to_string(p.bytes.size()) + " bytes (" + p.reason +
             "): " + proto::to_hex(p.bytes);
    case RecordedPacket::Kind::Packet: break;
  }
  const proto::Frame f = p.frame();
  return p.direction == Direction::RobotToHost ? describe_status(f) : describe_instruction(f);
}

}  // namespace darwin::hil
