#pragma once
// The firmware's receive state machine (CM730 CMFW; the servo-family firmwares are assumed to behave the
// same, UNCONFIRMED): hunt for FF FF, take ID (a third FF shifts the header by one), LENGTH, then exactly
// LENGTH more bytes; the packet is delivered complete with its checksum verified or flagged bad (a bad
// packet is consumed whole, not resynchronised inside, unlike protocols::StreamParser, which is a
// host-side parser). LENGTH is not checked beyond the impossible 0 and 1 (dynamixel-cm730-mx28.md §1.6 "no effective check").
// A gap longer than the inter-byte timeout (100 ms, TIMEOUT_MILISEC) inside a packet abandons it.
#include <array>
#include <cstdint>

#include "darwin/sim/bus/device.hpp"

namespace darwin::sim {

struct ReceiverStats {
  std::uint64_t packets = 0;        // complete packets with a good checksum
  std::uint64_t corrupt = 0;        // complete packets with a bad checksum
  std::uint64_t truncated = 0;      // partial packets abandoned after the inter-byte timeout
  std::uint64_t bad_length = 0;     // headers with LENGTH 0 or 1
  std::uint64_t garbage_bytes = 0;  // bytes outside any packet
};

class FirmwareReceiver {
 public:
  explicit FirmwareReceiver(BusTime inter_byte_timeout = std::chrono::milliseconds(100))
      : timeout_(inter_byte_timeout) {}

  // One byte received at `t`. Returns true when it completed a packet; packet() is then valid until
  // the next push().
  bool push(std::uint8_t byte, BusTime t);
  const InstructionPacket& packet() const { return packet_; }

  // Drops a partial packet whose last byte is older than the timeout (push() does this itself).
  bool abandon_if_stale(BusTime now);
  bool in_packet() const { return state_ != State::Idle; }
  void reset();
  BusTime inter_byte_timeout() const { return timeout_; }
  void set_inter_byte_timeout(BusTime t) { timeout_ = t; }
  const ReceiverStats& stats() const { return stats_; }

 private:
  enum class State : std::uint8_t { Idle, Header1, Id, Length, Body };
  BusTime timeout_;
  State state_ = State::Idle;
  BusTime last_{0};
  std::array<std::uint8_t, 4 + 255> buf_{};
  std::size_t size_ = 0;
  std::size_t need_ = 0;
  InstructionPacket packet_;
  ReceiverStats stats_;
};

}  // namespace darwin::sim
