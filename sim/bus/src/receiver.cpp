#include "darwin/sim/bus/receiver.hpp"

#include "darwin/protocols/packet.hpp"

namespace darwin::sim {

namespace p = darwin::protocols;

void FirmwareReceiver::reset() {
  state_ = State::Idle;
  size_ = need_ = 0;
}

bool FirmwareReceiver::abandon_if_stale(BusTime now) {
  if (state_ == State::Idle || now - last_ <= timeout_) return false;
  if (state_ == State::Header1)
    ++stats_.garbage_bytes;  // a lone FF
  else
    ++stats_.truncated;
  reset();
  return true;
}

bool FirmwareReceiver::push(std::uint8_t byte, BusTime t) {
  abandon_if_stale(t);
  last_ = t;
  switch (state_) {
    case State::Idle:
      if (byte == p::kHeaderByte) {
        state_ = State::Header1;
      } else {
        ++stats_.garbage_bytes;
      }
      return false;
    case State::Header1:
      if (byte == p::kHeaderByte) {
        buf_[0] = buf_[1] = p::kHeaderByte;
        size_ = 2;
        state_ = State::Id;
      } else {
        stats_.garbage_bytes += 2;
        state_ = State::Idle;
      }
      return false;
    case State::Id:
      if (byte == p::kHeaderByte) {
        ++stats_.garbage_bytes;  // FF FF FF: the header starts one byte later
        return false;
      }
      buf_[size_++] = byte;
      state_ = State::Length;
      return false;
    case State::Length:
      if (byte < 2) {
        ++stats_.bad_length;
        reset();
        return false;
      }
      buf_[size_++] = byte;
      need_ = static_cast<std::size_t>(byte) + 4;
      state_ = State::Body;
      return false;
    case State::Body:
      buf_[size_++] = byte;
      if (size_ < need_) return false;
      break;
  }
  // Complete: LENGTH + 4 bytes.
  const std::span<const std::uint8_t> raw(buf_.data(), size_);
  packet_.id = buf_[2];
  packet_.length = buf_[3];
  packet_.instruction = buf_[4];
  packet_.params = raw.subspan(5, size_ - 6);
  packet_.raw = raw;
  packet_.checksum_ok = p::checksum(raw.subspan(2, size_ - 3)) == buf_[size_ - 1];
  if (packet_.checksum_ok)
    ++stats_.packets;
  else
    ++stats_.corrupt;
  reset();
  return true;
}

}  // namespace darwin::sim
