#include "darwin/hil/bus_master.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace darwin::hil {

namespace proto = darwin::protocols;
using Clock = std::chrono::steady_clock;
using std::chrono::microseconds;

namespace {

constexpr std::size_t kStatusOverhead = 6;  // FF FF ID LEN ERR ... CHK
constexpr std::size_t kMaxReplyData = proto::kMaxParams;

std::string ms_text(microseconds us) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f ms", us.count() / 1000.0);
  return buf;
}

std::string id_text(std::uint8_t id) {
  return id == proto::kBroadcastId ? std::string("broadcast") : "ID " + std::to_string(id);
}

std::uint8_t code(proto::Instruction i) { return static_cast<std::uint8_t>(i); }

}  // namespace

microseconds compute_timeout(const TimingConfig& timing, std::uint32_t baud, std::size_t tx_bytes,
                             std::size_t rx_bytes, std::size_t replies) {
  const double rate = baud ? static_cast<double>(baud) : 1e6;
  const double wire_us =
      static_cast<double>(tx_bytes + rx_bytes) * timing.bits_per_byte / rate * 1e6 * timing.safety_factor;
  return microseconds(static_cast<std::int64_t>(std::ceil(wire_us))) +
         timing.reply_allowance * static_cast<std::int64_t>(replies) + timing.margin;
}

const char* to_string(TxStatus status) {
  switch (status) {
    case TxStatus::Ok: return "ok";
    case TxStatus::Timeout: return "timeout";
    case TxStatus::Corrupt: return "corrupt reply";
    case TxStatus::WrongId: return "reply from wrong ID";
    case TxStatus::BadReply: return "malformed reply";
    case TxStatus::InvalidArgument: return "invalid argument";
    case TxStatus::LinkError: return "link error";
  }
  return "?";
}

const char* to_string(BulkEntryState state) {
  switch (state) {
    case BulkEntryState::Pending: return "pending";
    case BulkEntryState::Answered: return "answered";
    case BulkEntryState::Silent: return "silent";
    case BulkEntryState::SilentChained: return "silent (after a silent device)";
    case BulkEntryState::Corrupt: return "corrupt";
  }
  return "?";
}

std::string TxResult::message() const {
  const bool bulk = instruction == code(proto::Instruction::BulkRead);
  std::string who = bulk && status == TxStatus::Ok ? std::string("BULK_READ") : id_text(id);
  std::string tries = attempts > 1 ? ", " + std::to_string(attempts) + " attempts" : std::string();
  std::string tail;
  if (bulk && expected) tail = " [BULK_READ: " + std::to_string(answered) + " of " + std::to_string(expected) + " answered]";
  switch (status) {
    case TxStatus::Ok:
      if (error) return who + ": status error: " + proto::describe_error(error) + tail;
      return who + ": ok" + tail;
    case TxStatus::Timeout:
      return who + ": no reply within " + ms_text(timeout) + " (timeout" + tries + ")" + tail;
    case TxStatus::Corrupt:
      return who + ": corrupt reply (" +
             (corrupt_reason == proto::DropReason::BadChecksum ? std::string("checksum")
                                                                : std::string(proto::to_string(corrupt_reason))) +
             tries + ")" + tail;
    case TxStatus::WrongId:
      return who + ": reply came from ID " + std::to_string(reply_id) + " instead (wrong ID" + tries + ")";
    case TxStatus::BadReply:
      return who + ": malformed reply (wrong data length" + tries + ")" + tail;
    case TxStatus::InvalidArgument:
      return who + ": invalid request: " + link_message;
    case TxStatus::LinkError:
      return link_message.empty() ? who + ": link error (" + hil::to_string(link) + ")" : link_message;
  }
  return who + ": ?";
}

// ---- BulkRead -----------------------------------------------------------------------------------

BulkRead::BulkRead(std::span<const proto::BulkReadEntry> entries) { set_entries(entries); }

bool BulkRead::set_entries(std::span<const proto::BulkReadEntry> entries) {
  requests_.clear();
  entries_.clear();
  data_.clear();
  request_.clear();
  index_by_id_.fill(-1);
  expected_rx_ = 0;
  first_failed_ = -1;
  // Duplicate IDs: only the first entry counts (as the devices do, dynamixel-cm730-mx28.md §2.1); reject them outright.
  for (const auto& e : entries) {
    if (e.id > proto::kMaxDeviceId || e.length == 0 || e.length > kMaxReplyData || index_by_id_[e.id] >= 0) {
      index_by_id_.fill(-1);
      requests_.clear();
      entries_.clear();
      return false;
    }
    index_by_id_[e.id] = static_cast<std::int16_t>(requests_.size());
    Entry entry;
    entry.request = e;
    entry.offset = data_.size();
    data_.resize(data_.size() + e.length, 0);
    requests_.push_back(e);
    entries_.push_back(entry);
    expected_rx_ += e.length + kStatusOverhead;
  }
  if (proto::encode_bulk_read(request_, requests_) != proto::EncodeStatus::Ok) {
    set_entries({});
    return false;
  }
  return true;
}

std::span<const std::uint8_t> BulkRead::data(std::size_t index) const {
  const auto& e = entries_[index];
  return std::span<const std::uint8_t>(data_).subspan(e.offset, e.request.length);
}

int BulkRead::index_of(std::uint8_t id) const { return index_by_id_[id]; }

bool BulkRead::byte(std::uint8_t id, std::uint8_t address, std::uint8_t& value) const {
  const int i = index_by_id_[id];
  if (i < 0 || !entries_[i].answered()) return false;
  const auto& r = entries_[i].request;
  if (address < r.address || address >= r.address + r.length) return false;
  value = data_[entries_[i].offset + (address - r.address)];
  return true;
}

bool BulkRead::word(std::uint8_t id, std::uint8_t address, std::uint16_t& value) const {
  const int i = index_by_id_[id];
  if (i < 0 || !entries_[i].answered()) return false;
  const auto& r = entries_[i].request;
  if (address < r.address || address + 2 > r.address + r.length) return false;
  value = proto::read_word(&data_[entries_[i].offset + (address - r.address)]);
  return true;
}

std::size_t BulkRead::answered_count() const {
  return static_cast<std::size_t>(
      std::count_if(entries_.begin(), entries_.end(), [](const Entry& e) { return e.answered(); }));
}

// ---- BusMaster ----------------------------------------------------------------------------------

BusMaster::BusMaster(ByteLink& link, BusMasterConfig config)
    : link_(link),
      config_(config),
      parser_(proto::ParserLimits{255, /*allow_broadcast_id=*/false, 65536}) {
  tx_.reserve(1024);
  rx_.resize(4096);
}

void BusMaster::set_config(const BusMasterConfig& config) {
  std::lock_guard lock(tx_mutex_);
  config_ = config;
}

microseconds BusMaster::timeout_for(std::size_t tx_bytes, std::size_t rx_bytes, std::size_t replies) const {
  return compute_timeout(config_.timing, link_.baud(), tx_bytes, rx_bytes, replies);
}

DeviceStats BusMaster::device_stats(std::uint8_t id) const {
  std::lock_guard lock(stats_mutex_);
  return stats_[id];
}

BusStats BusMaster::bus_stats() const {
  std::lock_guard lock(stats_mutex_);
  return bus_;
}

void BusMaster::reset_stats() {
  std::lock_guard lock(stats_mutex_);
  stats_.fill(DeviceStats{});
  bus_ = BusStats{};
}

void BusMaster::link_failed(TxResult& result, const LinkResult& link) {
  result.status = TxStatus::LinkError;
  result.link = link.status;
  result.link_message = link.message;
  std::lock_guard lock(stats_mutex_);
  ++bus_.link_errors;
}

namespace {
void count_reply(DeviceStats& s, std::uint8_t error) {
  ++s.answered;
  if (error) {
    ++s.status_errors;
    s.error_bits_seen |= error;
    for (int b = 0; b < 8; ++b)
      if (error & (1u << b)) ++s.error_bit_counts[b];
  }
}

TxResult invalid(std::uint8_t id, std::uint8_t instruction, std::string why) {
  TxResult r;
  r.status = TxStatus::InvalidArgument;
  r.id = id;
  r.instruction = instruction;
  r.link_message = std::move(why);
  return r;
}
}  // namespace

// Flushes input and writes tx_. Returns false (with result, and `also` if given, filled) on a link
// failure.
bool BusMaster::send(TxResult& result, TxResult* also) {
  auto failed = [&](const LinkResult& r) {
    link_failed(result, r);
    if (also) link_failed(*also, r);  // as the separate transaction would have failed too
    return false;
  };
  if (auto r = link_.discard_input(); !r.ok()) return failed(r);
  parser_.reset();
  const double rate = link_.baud() ? link_.baud() : 1e6;
  const auto write_timeout =
      microseconds(static_cast<std::int64_t>(tx_.size() * config_.timing.bits_per_byte / rate * 1e6 * 4)) +
      config_.write_margin;
  if (auto r = link_.write_all(tx_, write_timeout); !r.ok()) return failed(r);
  return true;
}

namespace {
// What the parser threw away while waiting for replies. Garbage before a header is a normal resync;
// anything else (checksum, impossible header, truncation) means a damaged packet.
struct DropTally {
  std::uint64_t bytes = 0;
  bool corrupt = false;
  proto::DropReason first_reason = proto::DropReason::BadChecksum;
  void note(proto::DropReason why, std::size_t n) {
    bytes += n;
    if (why == proto::DropReason::Garbage || n == 0) return;
    if (!corrupt) first_reason = why;
    corrupt = true;
  }
};
}  // namespace

BusMaster::Receive BusMaster::receive_more(Clock::time_point deadline, TxResult& result, std::uint64_t& rx) {
  const auto left = std::chrono::duration_cast<microseconds>(deadline - Clock::now());
  if (left.count() <= 0) return Receive::Deadline;
  const LinkResult r = link_.read_some(rx_, left);
  if (!r.ok()) {
    link_failed(result, r);
    return Receive::LinkFailed;
  }
  if (!r.bytes) return Receive::Nothing;
  rx += r.bytes;
  parser_.feed(std::span<const std::uint8_t>(rx_.data(), r.bytes));
  return Receive::Bytes;
}

// Waits for the status packet of result.id carrying out.size() data bytes. Sets result.status.
void BusMaster::wait_reply(TxResult& result, std::span<std::uint8_t> out, Clock::time_point deadline) {
  bool any_bytes = false, wrong = false;
  DropTally drops;
  std::uint64_t rx = 0;
  auto finish = [&](TxStatus s) {
    result.status = s;
    if (s == TxStatus::Corrupt) result.corrupt_reason = drops.first_reason;
    std::lock_guard lock(stats_mutex_);
    bus_.dropped_bytes += drops.bytes;
    bus_.rx_bytes += rx;
  };
  for (;;) {
    const proto::ParseEvent ev = parser_.next();
    if (ev.kind == proto::ParseEvent::Kind::Frame) {
      if (ev.frame.id != result.id) {
        wrong = true;
        result.reply_id = ev.frame.id;
        continue;
      }
      result.error = ev.frame.code;
      if (ev.frame.params.size() != out.size()) return finish(TxStatus::BadReply);
      std::copy(ev.frame.params.begin(), ev.frame.params.end(), out.begin());
      return finish(TxStatus::Ok);
    }
    if (ev.kind == proto::ParseEvent::Kind::Dropped) {
      drops.note(ev.reason, ev.dropped_bytes);
      continue;
    }
    const Receive got = receive_more(deadline, result, rx);
    if (got == Receive::Deadline) break;
    if (got == Receive::LinkFailed) {
      std::lock_guard lock(stats_mutex_);
      bus_.dropped_bytes += drops.bytes;
      bus_.rx_bytes += rx;
      return;
    }
    any_bytes = any_bytes || got == Receive::Bytes;
  }
  drops.note(proto::DropReason::Truncated, parser_.abandon_partial());
  if (drops.corrupt || (any_bytes && !wrong)) {
    if (!drops.corrupt) drops.first_reason = proto::DropReason::Garbage;
    return finish(TxStatus::Corrupt);
  }
  if (wrong) return finish(TxStatus::WrongId);
  return finish(TxStatus::Timeout);
}

TxResult BusMaster::unicast(std::uint8_t id, std::uint8_t instruction, std::span<std::uint8_t> out) {
  // Caller holds tx_mutex_ and has encoded tx_.
  const auto start = Clock::now();
  TxResult result;
  result.id = id;
  result.instruction = instruction;
  result.timeout = timeout_for(tx_.size(), out.size() + kStatusOverhead, 1);
  const int attempts = 1 + std::max(0, config_.retries);
  for (int a = 0; a < attempts; ++a) {
    result.attempts = a + 1;
    result.error = 0;
    {
      std::lock_guard lock(stats_mutex_);
      ++bus_.transactions;
      if (a > 0) ++bus_.retries;
      ++stats_[id].sent;
    }
    const auto t0 = Clock::now();
    if (!send(result)) break;
    wait_reply(result, out, t0 + result.timeout);
    {
      std::lock_guard lock(stats_mutex_);
      DeviceStats& s = stats_[id];
      switch (result.status) {
        case TxStatus::Ok: count_reply(s, result.error); break;
        case TxStatus::Timeout: ++s.timeouts; break;
        case TxStatus::Corrupt: ++s.corrupt; break;
        case TxStatus::BadReply:
          ++s.corrupt;
          break;
        case TxStatus::WrongId: ++s.wrong_id; break;
        default: break;
      }
    }
    if (result.status == TxStatus::Ok || result.status == TxStatus::LinkError) break;
  }
  result.elapsed = std::chrono::duration_cast<microseconds>(Clock::now() - start);
  return result;
}

TxResult BusMaster::broadcast(std::uint8_t id, std::uint8_t instruction) {
  const auto start = Clock::now();
  TxResult result;
  result.id = id;
  result.instruction = instruction;
  result.attempts = 1;
  {
    std::lock_guard lock(stats_mutex_);
    ++bus_.transactions;
    ++bus_.broadcasts;
    ++stats_[id].sent;
  }
  if (send(result)) result.status = TxStatus::Ok;
  result.elapsed = std::chrono::duration_cast<microseconds>(Clock::now() - start);
  return result;
}

TxResult BusMaster::ping(std::uint8_t id) {
  if (id > proto::kMaxDeviceId)
    return invalid(id, code(proto::Instruction::Ping),
                   "PING needs a device ID 0..253 (a broadcast PING is answered late by the CM730 only; use scan)");
  std::lock_guard lock(tx_mutex_);
  tx_.clear();
  proto::encode_ping(tx_, id);
  return unicast(id, code(proto::Instruction::Ping), {});
}

TxResult BusMaster::read(std::uint8_t id, std::uint8_t address, std::span<std::uint8_t> out) {
  if (id > proto::kMaxDeviceId)
    return invalid(id, code(proto::Instruction::Read), "READ needs a device ID 0..253 (broadcast READ gets no reply)");
  if (out.empty() || out.size() > kMaxReplyData)
    return invalid(id, code(proto::Instruction::Read), "READ length must be 1..253 bytes");
  if (address + out.size() > 256)
    return invalid(id, code(proto::Instruction::Read), "READ range runs past address 255");
  std::lock_guard lock(tx_mutex_);
  tx_.clear();
  proto::encode_read(tx_, id, address, static_cast<std::uint8_t>(out.size()));
  return unicast(id, code(proto::Instruction::Read), out);
}

TxResult BusMaster::read_byte(std::uint8_t id, std::uint8_t address, std::uint8_t& value) {
  std::uint8_t buf[1] = {0};
  TxResult r = read(id, address, buf);
  if (r.ok()) value = buf[0];
  return r;
}

TxResult BusMaster::read_word(std::uint8_t id, std::uint8_t address, std::uint16_t& value) {
  std::uint8_t buf[2] = {0, 0};
  TxResult r = read(id, address, buf);
  if (r.ok()) value = proto::read_word(buf);
  return r;
}

// WRITE and REG_WRITE: same layout, same reply rules.
TxResult BusMaster::write_instruction(proto::Instruction instruction, std::uint8_t id, std::uint8_t address,
                                      std::span<const std::uint8_t> data) {
  const auto instr = code(instruction);
  if (id > proto::kBroadcastId)
    return invalid(id, instr, proto::instruction_name(instr) + " needs ID 0..253 or 254 (broadcast)");
  std::lock_guard lock(tx_mutex_);
  tx_.clear();
  const auto st = instruction == proto::Instruction::Write ? proto::encode_write(tx_, id, address, data)
                                                           : proto::encode_reg_write(tx_, id, address, data);
  if (st != proto::EncodeStatus::Ok) return invalid(id, instr, proto::to_string(st));
  if (id == proto::kBroadcastId) return broadcast(id, instr);
  return unicast(id, instr, {});
}

TxResult BusMaster::write(std::uint8_t id, std::uint8_t address, std::span<const std::uint8_t> data) {
  return write_instruction(proto::Instruction::Write, id, address, data);
}

TxResult BusMaster::write_byte(std::uint8_t id, std::uint8_t address, std::uint8_t value) {
  const std::uint8_t buf[1] = {value};
  return write(id, address, buf);
}

TxResult BusMaster::write_word(std::uint8_t id, std::uint8_t address, std::uint16_t value) {
  std::uint8_t buf[2];
  proto::write_word(buf, value);
  return write(id, address, buf);
}

TxResult BusMaster::reg_write(std::uint8_t id, std::uint8_t address, std::span<const std::uint8_t> data) {
  return write_instruction(proto::Instruction::RegWrite, id, address, data);
}

TxResult BusMaster::action(std::uint8_t id) {
  const auto instr = code(proto::Instruction::Action);
  if (id > proto::kBroadcastId) return invalid(id, instr, "ACTION needs ID 0..253 or 254 (broadcast)");
  std::lock_guard lock(tx_mutex_);
  tx_.clear();
  proto::encode_action(tx_, id);
  if (id == proto::kBroadcastId) return broadcast(id, instr);
  return unicast(id, instr, {});
}

TxResult BusMaster::reset(std::uint8_t id) {
  const auto instr = code(proto::Instruction::Reset);
  if (id > proto::kMaxDeviceId)
    return invalid(id, instr, "RESET needs a single device ID 0..253 (refusing to factory-reset the whole bus)");
  std::lock_guard lock(tx_mutex_);
  tx_.clear();
  proto::encode_reset(tx_, id);
  return unicast(id, instr, {});
}

TxResult BusMaster::sync_write(std::uint8_t address, std::uint8_t bytes_per_device,
                               std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data) {
  const auto instr = code(proto::Instruction::SyncWrite);
  std::lock_guard lock(tx_mutex_);
  tx_.clear();
  const auto st = proto::encode_sync_write(tx_, address, bytes_per_device, ids, data);
  if (st != proto::EncodeStatus::Ok) return invalid(proto::kBroadcastId, instr, proto::to_string(st));
  {
    std::lock_guard slock(stats_mutex_);
    for (auto id : ids) ++stats_[id].sent;
  }
  return broadcast(proto::kBroadcastId, instr);
}

void BusMaster::run_bulk(BulkRead& plan, TxResult& result, Clock::time_point deadline) {
  std::size_t outstanding = plan.entries_.size();
  DropTally drops;
  std::uint64_t rx = 0;
  bool link_ok = true;
  Clock::time_point last_rx{};
  while (outstanding > 0) {
    const proto::ParseEvent ev = parser_.next();
    if (ev.kind == proto::ParseEvent::Kind::Frame) {
      const int i = plan.index_by_id_[ev.frame.id];
      if (i < 0) continue;  // a stray packet from an unlisted ID
      auto& e = plan.entries_[i];
      if (e.state != BulkEntryState::Pending) continue;  // duplicate
      --outstanding;
      e.error = ev.frame.code;
      if (ev.frame.params.size() != e.request.length) {
        e.state = BulkEntryState::Corrupt;
        continue;
      }
      std::copy(ev.frame.params.begin(), ev.frame.params.end(), plan.data_.begin() + e.offset);
      e.state = BulkEntryState::Answered;
      continue;
    }
    if (ev.kind == proto::ParseEvent::Kind::Dropped) {
      drops.note(ev.reason, ev.dropped_bytes);
      continue;
    }
    // After the first bytes, a quiet bus for chain_gap means the chain broke: stop waiting.
    const bool gap_on = rx > 0 && config_.timing.chain_gap.count() > 0;
    const Clock::time_point wait_until = gap_on ? std::min(deadline, last_rx + config_.timing.chain_gap) : deadline;
    const Receive got = receive_more(wait_until, result, rx);
    if (got == Receive::Bytes) last_rx = Clock::now();
    if (got == Receive::Deadline) break;
    if (got == Receive::LinkFailed) {
      link_ok = false;
      break;
    }
  }
  if (outstanding > 0) drops.note(proto::DropReason::Truncated, parser_.abandon_partial());

  // Classify: the first entry (in list order) that did not answer broke the chain; a corrupt packet
  // cannot be trusted for its ID, so it is attributed to that first missing entry.
  std::lock_guard lock(stats_mutex_);
  bus_.dropped_bytes += drops.bytes;
  bus_.rx_bytes += rx;
  plan.first_failed_ = -1;
  std::uint8_t errors = 0;
  std::uint16_t answered = 0;
  for (std::size_t i = 0; i < plan.entries_.size(); ++i) {
    auto& e = plan.entries_[i];
    DeviceStats& s = stats_[e.request.id];
    if (e.state == BulkEntryState::Answered) {
      ++answered;
      errors |= e.error;
      count_reply(s, e.error);
      continue;
    }
    if (e.state == BulkEntryState::Pending) {
      if (plan.first_failed_ < 0) {
        e.state = drops.corrupt ? BulkEntryState::Corrupt : BulkEntryState::Silent;
      } else {
        e.state = BulkEntryState::SilentChained;
      }
    }
    if (e.state == BulkEntryState::Corrupt) {
      ++s.corrupt;
    } else {
      ++s.timeouts;
    }
    if (plan.first_failed_ < 0) plan.first_failed_ = static_cast<int>(i);
  }
  result.answered = answered;
  result.error = errors;
  if (!link_ok) return;
  if (plan.first_failed_ < 0) {
    result.status = TxStatus::Ok;
    return;
  }
  const auto& f = plan.entries_[plan.first_failed_];
  result.id = f.request.id;
  result.status = f.state == BulkEntryState::Corrupt ? TxStatus::Corrupt : TxStatus::Timeout;
  result.corrupt_reason = drops.first_reason;
  result.error = f.error;
}

// Resets the plan's entries, counts the transaction and sets the deadline (caller holds tx_mutex_).
TxResult BusMaster::begin_bulk(BulkRead& plan) {
  TxResult result;
  result.id = proto::kBroadcastId;
  result.instruction = code(proto::Instruction::BulkRead);
  result.attempts = 1;
  result.expected = static_cast<std::uint16_t>(plan.entries_.size());
  for (auto& e : plan.entries_) {
    e.state = BulkEntryState::Pending;
    e.error = 0;
  }
  plan.first_failed_ = -1;
  result.timeout = timeout_for(plan.request_.size(), plan.expected_rx_, plan.entries_.size());
  std::lock_guard slock(stats_mutex_);
  ++bus_.transactions;
  ++bus_.bulk_reads;
  for (const auto& e : plan.entries_) ++stats_[e.request.id].sent;
  return result;
}

// Collects the replies of a request sent at t0 (or marks every entry silent if it was not sent).
void BusMaster::end_bulk(BulkRead& plan, TxResult& result, bool sent, Clock::time_point t0, Clock::time_point start) {
  if (sent) {
    run_bulk(plan, result, t0 + result.timeout);
  } else {
    for (auto& e : plan.entries_) e.state = BulkEntryState::SilentChained;
    plan.entries_.front().state = BulkEntryState::Silent;
    plan.first_failed_ = 0;
  }
  result.elapsed = std::chrono::duration_cast<microseconds>(Clock::now() - start);
}

TxResult BusMaster::bulk_read(BulkRead& plan) {
  const auto instr = code(proto::Instruction::BulkRead);
  if (!plan.valid()) return invalid(proto::kBroadcastId, instr, "BULK_READ needs at least one valid entry");
  std::lock_guard lock(tx_mutex_);
  const auto start = Clock::now();
  TxResult result = begin_bulk(plan);
  // send() writes tx_; swap the prepared request in without allocating.
  tx_.swap(plan.request_);
  const auto t0 = Clock::now();
  const bool sent = send(result);
  tx_.swap(plan.request_);
  end_bulk(plan, result, sent, t0, start);
  return result;
}

TxResult BusMaster::sync_write_bulk_read(std::uint8_t address, std::uint8_t bytes_per_device,
                                         std::span<const std::uint8_t> ids, std::span<const std::uint8_t> data,
                                         BulkRead& plan, TxResult& sync_result,
                                         const std::function<void()>& while_waiting) {
  if (!plan.valid()) {  // nothing to send together: exactly the two separate calls
    sync_result = sync_write(address, bytes_per_device, ids, data);
    if (while_waiting) while_waiting();
    return bulk_read(plan);
  }
  const auto sync_instr = code(proto::Instruction::SyncWrite);
  std::lock_guard lock(tx_mutex_);
  const auto start = Clock::now();
  tx_.clear();
  bool with_sync = true;
  if (const auto st = proto::encode_sync_write(tx_, address, bytes_per_device, ids, data); st != proto::EncodeStatus::Ok) {
    sync_result = invalid(proto::kBroadcastId, sync_instr, proto::to_string(st));  // only the BULK_READ goes out
    tx_.clear();
    with_sync = false;
  } else {
    // What sync_write() + broadcast() count and report.
    sync_result = TxResult{};
    sync_result.id = proto::kBroadcastId;
    sync_result.instruction = sync_instr;
    sync_result.attempts = 1;
    std::lock_guard slock(stats_mutex_);
    for (auto id : ids) ++stats_[id].sent;
    ++bus_.transactions;
    ++bus_.broadcasts;
    ++stats_[proto::kBroadcastId].sent;
  }
  TxResult result = begin_bulk(plan);
  tx_.insert(tx_.end(), plan.request_.begin(), plan.request_.end());  // within tx_'s reserved capacity
  const auto t0 = Clock::now();
  const bool sent = send(result, with_sync ? &sync_result : nullptr);
  if (with_sync) {
    if (sent) sync_result.status = TxStatus::Ok;
    sync_result.elapsed = std::chrono::duration_cast<microseconds>(Clock::now() - start);
  }
  if (while_waiting) while_waiting();
  end_bulk(plan, result, sent, t0, start);
  return result;
}

}  // namespace darwin::hil
