#include "darwin/protocols/stream_parser.hpp"

#include <algorithm>
#include <cstring>

namespace darwin::protocols {

const char* to_string(DropReason reason) {
  switch (reason) {
    case DropReason::Garbage: return "garbage before header";
    case DropReason::BadId: return "impossible ID";
    case DropReason::BadLength: return "impossible LENGTH";
    case DropReason::BadChecksum: return "checksum mismatch";
    case DropReason::Truncated: return "truncated packet (inter-byte timeout)";
    case DropReason::Overflow: return "receive buffer overflow";
  }
  return "?";
}

StreamParser::StreamParser(ParserLimits limits) : limits_(limits) {
  limits_.capacity = std::max<std::size_t>(limits_.capacity, 2 * 260);  // room for two full packets
  buffer_.reserve(limits_.capacity);
}

void StreamParser::reset() {
  buffer_.clear();
  head_ = pending_consume_ = pending_overflow_ = 0;
}

void StreamParser::compact() {
  head_ += pending_consume_;
  pending_consume_ = 0;
  if (head_ == 0) return;
  const std::size_t live = buffer_.size() - head_;
  if (live) std::memmove(buffer_.data(), buffer_.data() + head_, live);
  buffer_.resize(live);
  head_ = 0;
}

void StreamParser::feed(std::span<const std::uint8_t> bytes) {
  compact();
  stats_.bytes_in += bytes.size();
  if (bytes.size() >= limits_.capacity) {
    // Keep only the newest bytes that fit.
    const std::size_t skip = bytes.size() - limits_.capacity;
    pending_overflow_ += buffer_.size() + skip;
    buffer_.clear();
    bytes = bytes.subspan(skip);
  } else if (buffer_.size() + bytes.size() > limits_.capacity) {
    const std::size_t excess = buffer_.size() + bytes.size() - limits_.capacity;
    pending_overflow_ += excess;
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(excess));
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

ParseEvent StreamParser::drop(DropReason reason, std::size_t count) {
  head_ += count;
  stats_.dropped_bytes += count;
  switch (reason) {
    case DropReason::Garbage: ++stats_.garbage; break;
    case DropReason::BadId: ++stats_.bad_id; break;
    case DropReason::BadLength: ++stats_.bad_length; break;
    case DropReason::BadChecksum: ++stats_.bad_checksum; break;
    case DropReason::Truncated: ++stats_.truncated; break;
    case DropReason::Overflow: ++stats_.overflow; break;
  }
  ParseEvent ev;
  ev.kind = ParseEvent::Kind::Dropped;
  ev.reason = reason;
  ev.dropped_bytes = count;
  return ev;
}

ParseEvent StreamParser::next() {
  head_ += pending_consume_;
  pending_consume_ = 0;

  if (pending_overflow_) {
    const std::size_t n = pending_overflow_;
    pending_overflow_ = 0;
    ++stats_.overflow;
    stats_.dropped_bytes += n;
    ParseEvent ev;
    ev.kind = ParseEvent::Kind::Dropped;
    ev.reason = DropReason::Overflow;
    ev.dropped_bytes = n;
    return ev;
  }

  const std::uint8_t* data = buffer_.data() + head_;
  const std::size_t size = buffer_.size() - head_;
  if (size == 0) return {};

  // Locate the first FF FF.
  std::size_t i = 0;
  while (i + 1 < size && !(data[i] == kHeaderByte && data[i + 1] == kHeaderByte)) ++i;
  if (i + 1 >= size) {
    // No header in sight; a trailing FF may still start one.
    const std::size_t garbage = data[size - 1] == kHeaderByte ? size - 1 : size;
    if (garbage) return drop(DropReason::Garbage, garbage);
    return {};
  }
  if (i > 0) return drop(DropReason::Garbage, i);

  if (size < 3) return {};
  const std::uint8_t id = data[2];
  if (id == kHeaderByte) return drop(DropReason::Garbage, 1);  // FF FF FF: header starts one later
  if (id == kBroadcastId && !limits_.allow_broadcast_id) return drop(DropReason::BadId, 2);
  if (size < 4) return {};
  const std::uint8_t length = data[3];
  if (length < 2 || length > limits_.max_length) return drop(DropReason::BadLength, 2);
  const std::size_t total = static_cast<std::size_t>(length) + 4;
  if (size < total) return {};

  const auto packet = std::span<const std::uint8_t>(data, total);
  if (checksum(packet.subspan(2, total - 3)) != packet[total - 1])
    return drop(DropReason::BadChecksum, 2);

  ++stats_.frames;
  pending_consume_ = total;
  ParseEvent ev;
  ev.kind = ParseEvent::Kind::Frame;
  ev.frame.id = id;
  ev.frame.code = packet[4];
  ev.frame.params = packet.subspan(5, total - 6);
  ev.frame.raw = packet;
  return ev;
}

std::size_t StreamParser::abandon_partial() {
  head_ += pending_consume_;
  pending_consume_ = 0;
  const std::size_t n = buffer_.size() - head_;
  if (n == 0) return 0;
  drop(DropReason::Truncated, n);
  compact();
  return n;
}

}  // namespace darwin::protocols
