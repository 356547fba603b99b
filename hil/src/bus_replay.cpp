#include "darwin/hil/bus_replay.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>

namespace darwin::hil {

namespace proto = darwin::protocols;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kNoRecord = static_cast<std::size_t>(-1);  // Exchange::record when the robot spoke first
constexpr std::chrono::microseconds kWriteTimeout{1'000'000};

// "#57": a packet number as decode prints it.
std::string packet_ref(std::size_t number) {
  std::string s("#");
  s += std::to_string(number);
  return s;
}

std::string hex_byte(int b) {
  if (b < 0) return "--";
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%02X", static_cast<unsigned>(b));
  return buf;
}

std::vector<ReplyDifference::Byte> byte_differences(const proto::Bytes& expected, const proto::Bytes& got) {
  std::vector<ReplyDifference::Byte> out;
  for (std::size_t i = 0; i < std::max(expected.size(), got.size()); ++i) {
    const int e = i < expected.size() ? expected[i] : -1, g = i < got.size() ? got[i] : -1;
    if (e != g) out.push_back({i, e, g});
  }
  return out;
}

// The robot → host bytes of one exchange as the replay receives them.
struct Received {
  struct Packet {
    std::uint8_t id = 0;
    proto::Bytes bytes;
  };
  std::vector<Packet> packets;
  proto::Bytes undecodable;
};

class ReplyReader {
 public:
  ReplyReader() : stream_(Direction::RobotToHost) {}

  // Reads until `want` packets arrived (then takes only what is already there) or `deadline` passed.
  LinkResult collect(ByteLink& link, std::size_t want, Clock::time_point deadline, Received& into) {
    for (;;) {
      const bool enough = want > 0 && into.packets.size() >= want;
      auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now());
      if (enough || left.count() < 0) left = std::chrono::microseconds(0);
      const LinkResult r = link.read_some(buffer_, left);
      if (!r.ok()) return r;
      stream_.feed(std::span<const std::uint8_t>(buffer_.data(), r.bytes), [&](PacketStream::Item& item) {
        if (item.frame)
          into.packets.push_back({item.frame->id, std::move(item.bytes)});
        else
          into.undecodable.insert(into.undecodable.end(), item.bytes.begin(), item.bytes.end());
      });
      if (r.bytes == 0 && left.count() == 0) return LinkResult::success();
    }
  }

  // What the host does before it transmits: an incomplete reply is given up.
  void give_up_partial(Received& into) {
    const proto::Bytes rest = stream_.give_up_partial();
    into.undecodable.insert(into.undecodable.end(), rest.begin(), rest.end());
  }

 private:
  PacketStream stream_;
  std::array<std::uint8_t, 4096> buffer_{};
};

}  // namespace

Replayer::Replayer(const Recording& recording) : recording_(recording), packets_(split_packets(recording)) {
  std::vector<std::size_t> exchange_of(recording.records.size(), 0);
  for (std::size_t i = 0; i < recording.records.size(); ++i) {
    const Record& r = recording.records[i];
    if (r.direction == Direction::HostToRobot || exchanges_.empty()) {
      Exchange e;
      e.record = r.direction == Direction::HostToRobot ? i : kNoRecord;
      e.t_ns = r.t_ns;
      exchanges_.push_back(std::move(e));
    }
    exchange_of[i] = exchanges_.size() - 1;
  }
  const std::int64_t end_ns = recording.end ? recording.end->t_ns
                              : recording.records.empty() ? 0 : recording.records.back().t_ns;
  for (std::size_t k = 0; k < exchanges_.size(); ++k)
    exchanges_[k].next_t_ns = k + 1 < exchanges_.size() ? exchanges_[k + 1].t_ns : end_ns;
  for (std::size_t p = 0; p < packets_.size(); ++p) {
    const RecordedPacket& pk = packets_[p];
    Exchange& e = exchanges_[exchange_of[pk.record]];
    if (pk.direction == Direction::HostToRobot)
      e.requests.push_back(p);
    else if (pk.kind == RecordedPacket::Kind::Packet)
      e.replies.push_back(p);
    else
      e.undecodable_reply_bytes += pk.bytes.size();
  }
}

ReplayReport Replayer::run(ByteLink& link, const ReplayOptions& options,
                           const std::function<void(const ReplyDifference&)>& on_difference,
                           const volatile std::sig_atomic_t& stop) const {
  ReplayReport report;
  report.link = link.discard_input();
  if (!report.link.ok()) return report;
  ReplyReader reader;
  Received received;
  std::optional<std::size_t> current;  // the exchange whose replies `received` collects

  const auto found = [&](ReplyDifference d) {
    switch (d.kind) {
      case ReplyDifference::Kind::Differs: ++report.differing; break;
      case ReplyDifference::Kind::Missing: ++report.missing; break;
      case ReplyDifference::Kind::Extra: ++report.extra; break;
      case ReplyDifference::Kind::Undecodable: ++report.undecodable; break;
    }
    if (on_difference) on_difference(d);
    if (options.max_differences && report.differences() >= options.max_differences) report.stopped_early = true;
  };
  // Compares what came for exchange `k` with the recording, once it can no longer grow. Replies are
  // paired by ID in order, so one reply too many or too few does not shift all the others.
  const auto judge = [&](std::size_t k) {
    const Exchange& e = exchanges_[k];
    const auto extra = [&](const Received::Packet& got) {
      ReplyDifference d;
      d.kind = ReplyDifference::Kind::Extra;
      d.exchange = k;
      d.got = got.bytes;
      found(std::move(d));
    };
    std::size_t next = 0;  // first received packet not yet paired
    for (const std::size_t r : e.replies) {
      if (report.stopped_early) return;
      const RecordedPacket& want = packets_[r];
      ReplyDifference d;
      d.exchange = k;
      d.expected_packet = want.number;
      d.expected = want.bytes;
      std::size_t match = next;
      while (match < received.packets.size() && received.packets[match].id != want.frame().id) ++match;
      if (match == received.packets.size()) {
        d.kind = ReplyDifference::Kind::Missing;
        found(std::move(d));
        continue;
      }
      for (; next < match && !report.stopped_early; ++next) extra(received.packets[next]);
      next = match + 1;
      ++report.replies_compared;
      if (want.bytes == received.packets[match].bytes || report.stopped_early) continue;
      d.kind = ReplyDifference::Kind::Differs;
      d.got = received.packets[match].bytes;
      d.bytes = byte_differences(d.expected, d.got);
      found(std::move(d));
    }
    for (; next < received.packets.size() && !report.stopped_early; ++next) extra(received.packets[next]);
    if (report.stopped_early) return;
    if (received.undecodable.size() != e.undecodable_reply_bytes) {
      ReplyDifference d;
      d.kind = ReplyDifference::Kind::Undecodable;
      d.exchange = k;
      d.got = received.undecodable;
      d.expected_undecodable = e.undecodable_reply_bytes;
      d.got_undecodable = received.undecodable.size();
      found(std::move(d));
    }
    received = Received{};
  };

  for (std::size_t k = 0; k < exchanges_.size() && !report.stopped_early; ++k) {
    if (stop) {
      report.interrupted = true;
      break;
    }
    const Exchange& e = exchanges_[k];
    reader.give_up_partial(received);
    if (current) judge(*current);
    if (report.stopped_early) break;
    current = k;
    const auto sent = Clock::now();
    if (e.record != kNoRecord) {
      report.link = link.write_all(recording_.records[e.record].bytes, kWriteTimeout);
      if (!report.link.ok()) return report;
      ++report.exchanges_sent;
    }
    report.replies_expected += e.replies.size();
    const auto pause = std::chrono::nanoseconds(std::max<std::int64_t>(0, e.next_t_ns - e.t_ns));
    const auto wait = e.replies.empty() ? std::min<Clock::duration>(options.listen, pause) : Clock::duration(options.reply_wait);
    report.link = reader.collect(link, e.replies.size(), sent + wait, received);
    if (!report.link.ok()) return report;
  }
  if (current && !report.interrupted && !report.stopped_early) {
    // Anything still on its way after the last exchange is extra too.
    report.link = reader.collect(link, 0, Clock::now() + options.listen, received);
    if (!report.link.ok()) return report;
    reader.give_up_partial(received);
    judge(*current);
  }
  return report;
}

std::string Replayer::request_label(std::size_t k) const {
  const Exchange& e = exchanges_[k];
  if (e.requests.empty()) return "the start of the recording (no request)";
  // The last packet of the chunk is the one being answered (SYNC_WRITE + BULK_READ go as one chunk).
  for (auto it = e.requests.rbegin(); it != e.requests.rend(); ++it) {
    const RecordedPacket& p = packets_[*it];
    if (p.kind != RecordedPacket::Kind::Packet) continue;
    const std::uint8_t id = p.frame().id;
    return packet_ref(p.number) + " " + packet_kind_name(p) + (id == proto::kBroadcastId ? "" : " id " + std::to_string(id));
  }
  const RecordedPacket& p = packets_[e.requests.back()];
  return packet_ref(p.number) + " " + packet_kind_name(p);
}

std::string Replayer::byte_meaning(std::size_t exchange, std::uint8_t id, std::size_t size, std::size_t offset) const {
  // FF FF ID LENGTH ERROR data... CHECKSUM
  static constexpr const char* kHeader[] = {"header", "header", "id", "length", "error"};
  static_assert(std::size(kHeader) == proto::kHeaderSize + 1);
  if (offset < std::size(kHeader)) return kHeader[offset];
  if (offset + 1 == size) return "checksum";
  if (offset >= size) return {};
  for (const std::size_t r : exchanges_[exchange].requests)
    if (const auto start = reply_start_address(packets_[r], id)) {
      const std::size_t address = *start + offset - std::size(kHeader);
      return address < 256 ? register_label(id, static_cast<std::uint8_t>(address)) : std::string();
    }
  return {};
}

std::string Replayer::describe(const ReplyDifference& d, const ReplayOptions& options) const {
  const std::string to = request_label(d.exchange);
  switch (d.kind) {
    case ReplyDifference::Kind::Differs: {
      std::string s = packet_ref(d.expected_packet) + " STATUS id " +
                      std::to_string(packets_[d.expected_packet - 1].frame().id) +
                      " (reply to " + to + "): " + std::to_string(d.bytes.size()) + " of " +
                      std::to_string(std::max(d.expected.size(), d.got.size())) + " bytes differ:";
      const std::uint8_t id = packets_[d.expected_packet - 1].frame().id;
      for (std::size_t i = 0; i < d.bytes.size(); ++i) {
        const std::string what = byte_meaning(d.exchange, id, d.expected.size(), d.bytes[i].offset);
        s += std::string(i ? "," : "") + " @" + std::to_string(d.bytes[i].offset) + (what.empty() ? "" : " [" + what + "]") +
             " expected " + hex_byte(d.bytes[i].expected) + " got " + hex_byte(d.bytes[i].got);
      }
      return s;
    }
    case ReplyDifference::Kind::Missing:
      return packet_ref(d.expected_packet) + " (reply to " + to + "): missing, nothing came within " +
             std::to_string(options.reply_wait.count()) + " ms; expected " + proto::to_hex(d.expected);
    case ReplyDifference::Kind::Extra:
      return "extra reply after " + to + " (the recording has none here): " + proto::to_hex(d.got);
    case ReplyDifference::Kind::Undecodable:
      return "after " + to + ": " + std::to_string(d.got_undecodable) + " reply bytes were not packets, the recording had " +
             std::to_string(d.expected_undecodable) + (d.got.empty() ? "" : ": " + proto::to_hex(d.got));
  }
  return {};
}

}  // namespace darwin::hil
