#pragma once
// Replaying a bus recording against a robot or darwin-sim (`dxl replay`): the recorded host → robot
// chunks are sent again, in order, one exchange at a time, and the replies are compared with the
// recorded ones, packet by packet and byte by byte.
//
// An exchange is one recorded host chunk and the robot output that followed it before the host's next
// chunk. After sending it, the replay waits until as many status packets as the recording got have
// arrived (at most `reply_wait`); when the recording got none it listens for the shorter of `listen`
// and the recorded pause, so a reply where there was none is seen too. darwin-sim --clock lockstep
// advances one period per BULK_READ, so a lockstep session replayed against a fresh darwin-sim with the
// same options and seed gives identical replies.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "darwin/hil/bus_recording.hpp"
#include "darwin/hil/byte_link.hpp"
#include "darwin/hil/recorded_packets.hpp"

namespace darwin::hil {

struct ReplayOptions {
  std::chrono::milliseconds reply_wait{200};  // for the replies the recording got
  std::chrono::milliseconds listen{20};       // for replies the recording did not get
  std::size_t max_differences = 0;            // stop after this many (0: never)
};

struct ReplyDifference {
  enum class Kind : std::uint8_t {
    Differs,      // a reply came, with other bytes than recorded
    Missing,      // a recorded reply did not come
    Extra,        // a reply came where the recording had none (more than recorded)
    Undecodable,  // the bytes that were not packets differ in number from the recording's
  };
  struct Byte {
    std::size_t offset = 0;
    int expected = -1, got = -1;  // -1: the packet is shorter than this offset
  };
  Kind kind = Kind::Differs;
  std::size_t exchange = 0;
  std::size_t expected_packet = 0;  // the recorded packet's number (Differs, Missing), as decode prints it
  protocols::Bytes expected, got;
  std::vector<Byte> bytes;          // Differs: every offset that differs
  std::size_t expected_undecodable = 0, got_undecodable = 0;
};

struct ReplayReport {
  std::size_t exchanges_sent = 0, replies_expected = 0, replies_compared = 0;
  std::size_t differing = 0, missing = 0, extra = 0, undecodable = 0;
  bool interrupted = false, stopped_early = false;
  LinkResult link;  // not ok: the port failed during the replay
  std::size_t differences() const { return differing + missing + extra + undecodable; }
};

class Replayer {
 public:
  explicit Replayer(const Recording& recording);

  struct Exchange {
    std::size_t record = 0;                 // index of its host chunk in the recording (SIZE_MAX for
                                            // robot output before the host's first chunk: nothing to send)
    std::int64_t t_ns = 0, next_t_ns = 0;   // when it was sent; when the host spoke next (or the end)
    std::vector<std::size_t> requests;      // indices into packets(): what the host sent
    std::vector<std::size_t> replies;       // indices into packets(): status packets that followed
    std::size_t undecodable_reply_bytes = 0;
  };

  const std::vector<RecordedPacket>& packets() const { return packets_; }
  const std::vector<Exchange>& exchanges() const { return exchanges_; }

  // Sends every exchange over `link`; `on_difference` sees each difference as it is found. Stops
  // early when `stop` becomes non-zero or the link fails (both in the report).
  ReplayReport run(ByteLink& link, const ReplayOptions& options,
                   const std::function<void(const ReplyDifference&)>& on_difference,
                   const volatile std::sig_atomic_t& stop) const;

  // One line: "#57 STATUS id 1 (reply to #56 READ id 1): 2 of 8 bytes differ: @5 expected 0x00 got 0x08, ..."
  std::string describe(const ReplyDifference& d, const ReplayOptions& options) const;

 private:
  std::string request_label(std::size_t exchange) const;
  // What byte `offset` of a `size`-byte status packet from `id` is: "error", "GYRO_Z high", "checksum".
  std::string byte_meaning(std::size_t exchange, std::uint8_t id, std::size_t size, std::size_t offset) const;

  const Recording& recording_;
  std::vector<RecordedPacket> packets_;
  std::vector<Exchange> exchanges_;
};

}  // namespace darwin::hil
