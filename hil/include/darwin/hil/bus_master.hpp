#pragma once
// BusMaster: Dynamixel 1.0 host side over a ByteLink (reference dynamixel-cm730-mx28.md §1, §2, §6.3).
//
//  * One transaction at a time (internal mutex); the input queue is discarded before every transmit.
//  * PING, READ, WRITE, REG_WRITE, ACTION, RESET, SYNC_WRITE, BULK_READ. Broadcast (ID 254)
//    instructions and SYNC_WRITE wait for no reply.
//  * Replies are parsed with protocols::StreamParser (allow_broadcast_id = false), which resynchronises
//    on garbage; a reply counts only if it comes from the addressed ID.
//  * Unicast transactions are retried (config.retries, default 2) on timeout / corrupt / wrong ID /
//    malformed replies; never on link failures. BULK_READ is never retried (it is a cyclic read).
//  * A status reply carrying error bits is a COMPLETED transaction (status Ok); its error byte is in
//    TxResult::error and counted in the per-device statistics.
//  * No exceptions; no allocation per transaction after construction (messages are built on demand).
//
// Reply deadline per attempt (starts just before the request is written):
//
//     timeout = (tx_bytes + rx_bytes) * bits_per_byte / baud * safety_factor
//             + replies * reply_allowance
//             + margin
//
//   tx_bytes   bytes of the instruction packet
//   rx_bytes   bytes of all expected status packets (6 + data length each)
//   replies    number of status packets expected (1 for unicast, N for a BULK_READ of N devices)
//   defaults   bits_per_byte = 10 (8N1), safety_factor = 1.5, reply_allowance = 0.5 ms (covers the
//              MX-28 factory Return Delay Time of 500 us; the DARwIn firmware installer sets 0),
//              margin = 5 ms (USB round trip with a 1 ms FTDI latency timer, pty scheduling).
//   Example: READ 2 bytes at 1 Mbps: (8 + 8) * 10 / 1e6 * 1.5 = 0.24 ms + 0.5 ms + 5 ms = 5.74 ms.
//   On a pty the baud is nominal and the margin dominates. With the FTDI latency timer at its
//   16 ms default, replies arrive late: set it to 1 ms (serial_link.hpp) or raise the margin.
//
// A BULK_READ also ends early when the chain has broken: once some reply bytes arrived and then
// nothing for `chain_gap` (default 3 ms), the rest will not come (on the CM730 a silent device
// silences every device listed after it; the bus is quiet). Without this, one lost reply costs the
// whole deadline, longer than a control period. Raise it with the 16 ms FTDI latency timer; 0 = off.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "darwin/hil/byte_link.hpp"
#include "darwin/protocols/packet.hpp"
#include "darwin/protocols/stream_parser.hpp"

namespace darwin::hil {

struct TimingConfig {
  double bits_per_byte = 10.0;
  double safety_factor = 1.5;
  std::chrono::microseconds reply_allowance{500};
  std::chrono::microseconds margin{5000};
  std::chrono::microseconds chain_gap{3000};
};

// The formula above.
std::chrono::microseconds compute_timeout(const TimingConfig& timing, std::uint32_t baud,
                                          std::size_t tx_bytes, std::size_t rx_bytes,
                                          std::size_t replies);

struct BusMasterConfig {
  TimingConfig timing;
  int retries = 2;  // extra attempts for unicast transactions (0 = try once)
  // Deadline for handing a packet to the driver: byte time * 4 + this.
  std::chrono::microseconds write_margin{100'000};
};

enum class TxStatus : std::uint8_t {
  Ok,               // done; for replies: a valid status packet from the addressed ID (see `error`)
  Timeout,          // nothing (valid) arrived within the deadline, no bytes at all
  Corrupt,          // bytes arrived but no valid packet (checksum, truncated, impossible header)
  WrongId,          // only valid packets from other IDs arrived
  BadReply,         // a valid packet from the ID but with the wrong number of data bytes
  InvalidArgument,  // the request cannot be encoded (ID > 253 where a device is required, too long...)
  LinkError,        // the ByteLink failed (device vanished, I/O error); see `link`
};
const char* to_string(TxStatus status);

struct TxResult {
  TxStatus status = TxStatus::Ok;
  std::uint8_t id = 0;        // addressed ID (254 = broadcast)
  std::uint8_t instruction = 0;
  std::uint8_t error = 0;     // ERROR byte of the reply (0 when none or no reply)
  std::uint8_t reply_id = 0;  // WrongId: the ID that answered instead
  int attempts = 0;
  std::chrono::microseconds timeout{0};  // per-attempt deadline used
  std::chrono::microseconds elapsed{0};  // whole call, all attempts
  protocols::DropReason corrupt_reason = protocols::DropReason::BadChecksum;  // for Corrupt
  std::uint16_t answered = 0, expected = 0;  // BULK_READ: replies received / listed devices
  LinkStatus link = LinkStatus::Ok;
  std::string link_message;   // filled only for LinkError

  bool ok() const { return status == TxStatus::Ok; }
  bool has_device_error() const { return error != 0; }
  // "ID 7: no reply within 5.7 ms (timeout, 3 attempts)", "ID 7: corrupt reply (checksum)",
  // "ID 7: status error: overload|range". Empty-error success: "ID 7: ok".
  std::string message() const;
};

// ---- BULK_READ -----------------------------------------------------------------------------------
enum class BulkEntryState : std::uint8_t {
  Pending,        // not run yet
  Answered,       // a valid status packet arrived (its error byte may still carry flags)
  Silent,         // no reply, and every entry listed before it answered: this one broke the chain
  SilentChained,  // no reply, listed after a silent/corrupt entry (expected silence on a chained bus)
  Corrupt,        // a packet with this ID arrived but was corrupt or had the wrong length
};
const char* to_string(BulkEntryState state);

// A prepared BULK_READ: request bytes and result storage are allocated once, here. Reuse it every cycle.
class BulkRead {
 public:
  BulkRead() = default;
  explicit BulkRead(std::span<const protocols::BulkReadEntry> entries);
  // Replaces the entry list (allocates). Returns false (and keeps nothing) if it cannot be encoded.
  bool set_entries(std::span<const protocols::BulkReadEntry> entries);

  struct Entry {
    protocols::BulkReadEntry request;
    BulkEntryState state = BulkEntryState::Pending;
    std::uint8_t error = 0;
    std::size_t offset = 0;  // into the shared data buffer
    bool answered() const { return state == BulkEntryState::Answered; }
  };

  bool valid() const { return !request_.empty(); }
  std::size_t size() const { return entries_.size(); }
  const Entry& entry(std::size_t index) const { return entries_[index]; }
  std::span<const Entry> entries() const { return entries_; }
  // Data of entry `index` (length bytes; stale from an earlier cycle unless answered()).
  std::span<const std::uint8_t> data(std::size_t index) const;
  // Index of the entry for `id`, or -1.
  int index_of(std::uint8_t id) const;
  // Convenience: value at `address` of device `id` if that device answered this cycle and the
  // address lies inside its range. Returns false otherwise.
  bool byte(std::uint8_t id, std::uint8_t address, std::uint8_t& value) const;
  bool word(std::uint8_t id, std::uint8_t address, std::uint16_t& value) const;

  std::size_t answered_count() const;
  // Index of the first Silent/Corrupt entry (the one that broke the chain), or -1 if all answered.
  int first_failed() const { return first_failed_; }
  bool all_answered() const { return first_failed_ < 0 && !entries_.empty() && entries_.front().state == BulkEntryState::Answered; }
  // Bytes of all expected replies: sum over entries of (length + 6).
  std::size_t expected_reply_bytes() const { return expected_rx_; }
  std::span<const std::uint8_t> request_bytes() const { return request_; }

 private:
  friend class BusMaster;
  std::vector<protocols::BulkReadEntry> requests_;
  std::vector<Entry> entries_;
  std::vector<std::uint8_t> data_;
  protocols::Bytes request_;
  std::array<std::int16_t, 256> index_by_id_{};
  std::size_t expected_rx_ = 0;
  int first_failed_ = -1;
};

// ---- statistics ----------------------------------------------------------------------------------
struct DeviceStats {
  std::uint64_t sent = 0;           // instruction packets addressed to this ID (bulk entries included)
  std::uint64_t answered = 0;       // valid status packets received from it
  std::uint64_t timeouts = 0;       // attempts / bulk entries that got no reply
  std::uint64_t corrupt = 0;        // checksum failures, truncated or malformed replies attributed to it
  std::uint64_t wrong_id = 0;       // attempts where another ID answered instead
  std::uint64_t status_errors = 0;  // replies whose ERROR byte was non-zero
  std::uint8_t error_bits_seen = 0; // OR of every ERROR byte received
  std::array<std::uint64_t, 8> error_bit_counts{};  // per bit, index = bit number
};

struct BusStats {
  std::uint64_t transactions = 0;
  std::uint64_t retries = 0;
  std::uint64_t broadcasts = 0;
  std::uint64_t bulk_reads = 0;
  std::uint64_t link_errors = 0;
  std::uint64_t rx_bytes = 0;
  std::uint64_t dropped_bytes = 0;  // garbage / corrupt bytes discarded by the parser
};

class BusMaster {
 public:
  explicit BusMaster(ByteLink& link, BusMasterConfig config = {});

  BusMaster(const BusMaster&) = delete;
  BusMaster& operator=(const BusMaster&) = delete;

  TxResult ping(std::uint8_t id);
  // Reads out.size() bytes (1..~250) from `address`.
  TxResult read(std::uint8_t id, std::uint8_t address, std::span<std::uint8_t> out);
  TxResult read_byte(std::uint8_t id, std::uint8_t address, std::uint8_t& value);
  TxResult read_word(std::uint8_t id, std::uint8_t address, std::uint16_t& value);
  // id may be 254 (broadcast: no reply awaited).
  TxResult write(std::uint8_t id, std::uint8_t address, std::span<const std::uint8_t> data);
  TxResult write_byte(std::uint8_t id, std::uint8_t address, std::uint8_t value);
  TxResult write_word(std::uint8_t id, std::uint8_t address, std::uint16_t value);
  TxResult reg_write(std::uint8_t id, std::uint8_t address, std::span<const std::uint8_t> data);
  TxResult action(std::uint8_t id = protocols::kBroadcastId);
  TxResult reset(std::uint8_t id);
  // `data` holds ids.size() slices of bytes_per_device bytes. No reply.
  TxResult sync_write(std::uint8_t address, std::uint8_t bytes_per_device,
                      std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data);
  // Sends the prepared request and fills `plan` (entry states, error bytes, data). Replies are matched
  // by the ID inside each packet, not by position. status: Ok if every entry answered; otherwise the
  // status of the first failed entry (Timeout / Corrupt) with id = that entry's ID.
  TxResult bulk_read(BulkRead& plan);
  // sync_write() then bulk_read(plan) as one link write: the same bytes in the same order, but one
  // input flush and one write() instead of two (on a pty every write wakes the far end through the
  // kernel; on a serial adapter two quick writes leave the wire back to back anyway). `sync_result`
  // gets what sync_write() would have returned; the BULK_READ's result is returned, its deadline as in
  // bulk_read(). `while_waiting` (may be empty) runs once the request is out (or failed), before the
  // replies are awaited: caller work that can overlap the devices' answer.
  TxResult sync_write_bulk_read(std::uint8_t address, std::uint8_t bytes_per_device,
                                std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data,
                                BulkRead& plan, TxResult& sync_result,
                                const std::function<void()>& while_waiting = {});

  // Statistics are guarded by their own lock: readable from any thread at any time.
  DeviceStats device_stats(std::uint8_t id) const;
  BusStats bus_stats() const;
  void reset_stats();

  const BusMasterConfig& config() const { return config_; }
  void set_config(const BusMasterConfig& config);  // takes the transaction lock
  ByteLink& link() { return link_; }
  // The per-attempt deadline this master uses for the given byte counts (compute_timeout with the
  // link's baud and this config).
  std::chrono::microseconds timeout_for(std::size_t tx_bytes, std::size_t rx_bytes, std::size_t replies) const;

 private:
  TxResult unicast(std::uint8_t id, std::uint8_t instruction, std::span<std::uint8_t> out);
  TxResult broadcast(std::uint8_t id, std::uint8_t instruction);
  bool send(TxResult& result, TxResult* also = nullptr);
  TxResult begin_bulk(BulkRead& plan);
  void end_bulk(BulkRead& plan, TxResult& result, bool sent, std::chrono::steady_clock::time_point t0,
                std::chrono::steady_clock::time_point start);
  void wait_reply(TxResult& result, std::span<std::uint8_t> out,
                  std::chrono::steady_clock::time_point deadline);
  void run_bulk(BulkRead& plan, TxResult& result, std::chrono::steady_clock::time_point deadline);
  void link_failed(TxResult& result, const LinkResult& link);
  TxResult write_instruction(protocols::Instruction instruction, std::uint8_t id, std::uint8_t address,
                             std::span<const std::uint8_t> data);
  // Waits (until `deadline`) for more reply bytes and feeds them to the parser.
  enum class Receive : std::uint8_t { Bytes, Nothing, Deadline, LinkFailed };
  Receive receive_more(std::chrono::steady_clock::time_point deadline, TxResult& result, std::uint64_t& rx);

  ByteLink& link_;
  BusMasterConfig config_;
  mutable std::mutex tx_mutex_;
  protocols::Bytes tx_;
  std::vector<std::uint8_t> rx_;
  protocols::StreamParser parser_;

  mutable std::mutex stats_mutex_;
  std::array<DeviceStats, 256> stats_{};
  BusStats bus_{};
};

}  // namespace darwin::hil
