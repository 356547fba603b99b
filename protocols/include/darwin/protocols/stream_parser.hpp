#pragma once
// Incremental Dynamixel 1.0 stream parser: feed it arbitrary chunks as they come off a link, then pull
// events. It finds FF FF headers, rejects impossible headers, verifies checksums, resynchronises after
// garbage and says what it dropped and why. No allocation after construction.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "darwin/protocols/packet.hpp"

namespace darwin::protocols {

enum class DropReason : std::uint8_t {
  Garbage,      // bytes before a header
  BadId,        // ID byte 0xFF (or broadcast where not allowed)
  BadLength,    // LENGTH below 2 or above the configured maximum
  BadChecksum,  // complete packet whose checksum does not match
  Truncated,    // partial packet abandoned by the owner (inter-byte timeout)
  Overflow,     // buffer full: oldest bytes discarded
};
const char* to_string(DropReason reason);

struct ParserLimits {
  std::uint8_t max_length = 255;  // LENGTH above this is treated as impossible
  bool allow_broadcast_id = true; // false when parsing status packets (no device answers as 254)
  std::size_t capacity = 4096;    // bytes buffered at most
};

struct ParserStats {
  std::uint64_t frames = 0;
  std::uint64_t bytes_in = 0;
  std::uint64_t dropped_bytes = 0;
  std::uint64_t garbage = 0, bad_id = 0, bad_length = 0, bad_checksum = 0, truncated = 0, overflow = 0;
};

struct ParseEvent {
  enum class Kind : std::uint8_t { NeedMore, Frame, Dropped };
  Kind kind = Kind::NeedMore;
  Frame frame;                       // valid for Kind::Frame until the next feed()/next()
  DropReason reason = DropReason::Garbage;
  std::size_t dropped_bytes = 0;     // for Kind::Dropped
};

class StreamParser {
 public:
  explicit StreamParser(ParserLimits limits = {});

  // Appends bytes. If the buffer would overflow, the oldest bytes are discarded (counted in stats and
  // reported by the next call to next()).
  void feed(std::span<const std::uint8_t> bytes);

  // The next packet or drop; NeedMore when the buffered bytes do not yet decide anything.
  ParseEvent next();

  // Gives up on whatever partial packet is buffered (called after an inter-byte timeout).
  // Returns the number of bytes dropped (0 if nothing was buffered).
  std::size_t abandon_partial();

  void reset();
  std::size_t buffered() const { return buffer_.size() - head_ - pending_consume_; }
  const ParserStats& stats() const { return stats_; }
  const ParserLimits& limits() const { return limits_; }

 private:
  ParseEvent drop(DropReason reason, std::size_t count);
  void compact();

  ParserLimits limits_;
  std::vector<std::uint8_t> buffer_;
  std::size_t head_ = 0;
  std::size_t pending_consume_ = 0;  // bytes of the frame handed out last, consumed on the next call
  std::size_t pending_overflow_ = 0;
  ParserStats stats_;
};

}  // namespace darwin::protocols
