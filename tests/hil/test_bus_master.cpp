// BusMaster against a scripted peer on a real pty.
#include <atomic>
#include <chrono>
#include <functional>
#include <gtest/gtest.h>
#include <thread>
#include <vector>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "alloc_counter.hpp"
#include "scripted_peer.hpp"

namespace {

using namespace std::chrono_literals;
namespace proto = darwin::protocols;
using darwin::hil::BulkEntryState;
using darwin::hil::BulkRead;
using darwin::hil::BusMaster;
using darwin::hil::BusMasterConfig;
using darwin::hil::LinkStatus;
using darwin::hil::SerialLink;
using darwin::hil::SerialOptions;
using darwin::hil::TxStatus;
using darwin::hil::test::Bytes;
using darwin::hil::test::Response;
using darwin::hil::test::ScriptedPeer;
using darwin::hil::test::status_packet;
using darwin::hil::test::with_bad_checksum;
using darwin::hil::test::with_garbage_prefix;

class BusMasterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(peer.ok()) << peer.error();
    SerialOptions o;
    o.diagnostics = [](std::string_view) {};
    auto r = SerialLink::open(peer.slave_path(), o);
    ASSERT_NE(r.link, nullptr) << r.status.message;
    link = std::move(r.link);
  }
  // The default margin is generous: on a loaded 2-core CI machine the peer thread can be descheduled
  // for tens of ms. Tests about timeouts pass a small margin explicitly.
  BusMaster make(int retries = 2, std::chrono::microseconds margin = 300ms) {
    BusMasterConfig c;
    c.retries = retries;
    c.timing.margin = margin;
    return BusMaster(*link, c);
  }

  ScriptedPeer peer;
  std::unique_ptr<SerialLink> link;
};

TEST(Timeout, FormulaMatchesTheDocumentedExample) {
  darwin::hil::TimingConfig t;  // defaults: 10 bits, x1.5, 0.5 ms per reply, 5 ms margin
  // READ 2 bytes: 8 bytes out, 8 back at 1 Mbps: 16 * 10 us * 1.5 = 240 us.
  EXPECT_EQ(darwin::hil::compute_timeout(t, 1'000'000, 8, 8, 1), 240us + 500us + 5000us);
  // Half the rate doubles the wire time only.
  EXPECT_EQ(darwin::hil::compute_timeout(t, 500'000, 8, 8, 1), 480us + 500us + 5000us);
  // BULK_READ CM730 + 20 servos x 6 bytes: 69 bytes out, 36 + 20 * 12 back, 21 replies.
  EXPECT_EQ(darwin::hil::compute_timeout(t, 1'000'000, 69, 276, 21), 5175us + 21 * 500us + 5000us);
  t.margin = 0us;
  t.reply_allowance = 0us;
  EXPECT_EQ(darwin::hil::compute_timeout(t, 1'000'000, 6, 6, 1), 180us);
}

TEST_F(BusMasterTest, PingSuccessAndExactRequestBytes) {
  peer.add_mx28(1);
  auto bus = make();
  auto r = bus.ping(1);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r.attempts, 1);
  EXPECT_EQ(r.error, 0);
  EXPECT_EQ(r.message(), "ID 1: ok");
  ASSERT_EQ(peer.request_count(), 1u);
  EXPECT_EQ(peer.requests()[0], (Bytes{0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB}));
  const auto s = bus.device_stats(1);
  EXPECT_EQ(s.sent, 1u);
  EXPECT_EQ(s.answered, 1u);
  EXPECT_EQ(s.timeouts, 0u);
}

TEST_F(BusMasterTest, ReadWordAndBytes) {
  peer.add_mx28(1);
  std::uint8_t pos[2];
  proto::write_word(pos, 2048);
  peer.poke(1, proto::mx28::kPresentPosition, pos);
  auto bus = make();
  std::uint16_t v = 0;
  auto r = bus.read_word(1, proto::mx28::kPresentPosition, v);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(v, 2048);
  EXPECT_EQ(peer.requests().back(), (Bytes{0xFF, 0xFF, 0x01, 0x04, 0x02, 0x24, 0x02, 0xD2}));
  std::uint8_t model[2];
  ASSERT_TRUE(bus.read(1, proto::common::kModelNumber, model).ok());
  EXPECT_EQ(proto::read_word(model), proto::mx28::kModelNumber);
}

TEST_F(BusMasterTest, WriteChangesTheDeviceAndGetsAStatus) {
  peer.add_mx28(3);
  auto bus = make();
  auto r = bus.write_byte(3, proto::mx28::kTorqueEnable, 1);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(peer.table(3)[proto::mx28::kTorqueEnable], 1);
  r = bus.write_word(3, proto::mx28::kGoalPosition, 1000);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(proto::read_word(&peer.table(3)[proto::mx28::kGoalPosition]), 1000);
  EXPECT_TRUE(bus.reg_write(3, proto::mx28::kLed, std::vector<std::uint8_t>{1}).ok());
  EXPECT_TRUE(bus.reset(3).ok());
  EXPECT_TRUE(bus.action(3).ok());
}

TEST_F(BusMasterTest, SilentDeviceTimesOutAfterBoundedRetries) {
  auto bus = make(2, 5ms);
  const auto t0 = std::chrono::steady_clock::now();
  auto r = bus.ping(7);
  const auto dt = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(r.status, TxStatus::Timeout);
  EXPECT_EQ(r.attempts, 3);
  EXPECT_GE(dt, 3 * r.timeout);
  EXPECT_LT(dt, 3 * r.timeout + 500ms);
  EXPECT_TRUE(peer.wait_for_requests(3, 1s));  // the peer thread logs the last one asynchronously
  EXPECT_EQ(peer.request_count(), 3u);
  EXPECT_NE(r.message().find("ID 7: no reply within 5."), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("(timeout, 3 attempts)"), std::string::npos) << r.message();
  const auto s = bus.device_stats(7);
  EXPECT_EQ(s.sent, 3u);
  EXPECT_EQ(s.timeouts, 3u);
  EXPECT_EQ(s.answered, 0u);
  EXPECT_EQ(bus.bus_stats().retries, 2u);
}

TEST_F(BusMasterTest, CorruptReplyThenRetrySucceeds) {
  peer.add_mx28(1);
  std::atomic<int> calls{0};
  peer.set_script([&](const proto::Frame&, std::optional<Response> def) -> std::optional<Response> {
    if (calls++ == 0 && def) def->bytes = with_bad_checksum(def->bytes);
    return def;
  });
  auto bus = make();
  auto r = bus.ping(1);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r.attempts, 2);
  const auto s = bus.device_stats(1);
  EXPECT_EQ(s.sent, 2u);
  EXPECT_EQ(s.corrupt, 1u);
  EXPECT_EQ(s.answered, 1u);
}

TEST_F(BusMasterTest, AlwaysCorruptIsReportedAsChecksum) {
  peer.add_mx28(1);
  peer.set_script([](const proto::Frame&, std::optional<Response> def) -> std::optional<Response> {
    if (def) def->bytes = with_bad_checksum(def->bytes);
    return def;
  });
  auto bus = make(1);
  auto r = bus.ping(1);
  EXPECT_EQ(r.status, TxStatus::Corrupt);
  EXPECT_EQ(r.attempts, 2);
  EXPECT_NE(r.message().find("ID 1: corrupt reply (checksum"), std::string::npos) << r.message();
  EXPECT_EQ(bus.device_stats(1).corrupt, 2u);
}

TEST_F(BusMasterTest, TruncatedReplyIsCorrupt) {
  peer.add_mx28(1);
  peer.set_script([](const proto::Frame&, std::optional<Response> def) -> std::optional<Response> {
    if (def) def->bytes.resize(def->bytes.size() - 2);
    return def;
  });
  auto bus = make(0);
  auto r = bus.ping(1);
  EXPECT_EQ(r.status, TxStatus::Corrupt);
  EXPECT_EQ(r.corrupt_reason, proto::DropReason::Truncated);
}

TEST_F(BusMasterTest, ReplyFromWrongIdIsRejected) {
  peer.set_script([](const proto::Frame& f, std::optional<Response>) -> std::optional<Response> {
    return Response{status_packet(static_cast<std::uint8_t>(f.id + 1), 0)};
  });
  auto bus = make(1);
  auto r = bus.ping(4);
  EXPECT_EQ(r.status, TxStatus::WrongId);
  EXPECT_EQ(r.reply_id, 5);
  EXPECT_NE(r.message().find("reply came from ID 5"), std::string::npos);
  EXPECT_EQ(bus.device_stats(4).wrong_id, 2u);
  EXPECT_EQ(bus.device_stats(5).answered, 0u);
}

TEST_F(BusMasterTest, GarbageFirstAndChunkedRepliesResynchronise) {
  peer.add_mx28(1);
  peer.set_script([](const proto::Frame&, std::optional<Response> def) -> std::optional<Response> {
    def->bytes = with_garbage_prefix(def->bytes);
    def->chunk_size = 2;
    def->chunk_gap = 500us;
    return def;
  });
  auto bus = make(0);
  std::uint16_t v = 0;
  auto r = bus.read_word(1, proto::mx28::kPresentPosition, v);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_GT(bus.bus_stats().dropped_bytes, 0u);
}

TEST_F(BusMasterTest, ReplyLaterThanTheDeadlineTimesOutAndIsFlushedBeforeTheNextTransmit) {
  peer.add_mx28(1);
  std::atomic<int> calls{0};
  peer.set_script([&](const proto::Frame&, std::optional<Response> def) -> std::optional<Response> {
    if (calls++ == 0) def->delay = 100ms;
    return def;
  });
  auto bus = make(0, 5ms);
  EXPECT_EQ(bus.ping(1).status, TxStatus::Timeout);
  std::this_thread::sleep_for(400ms);  // the late reply lands in our input queue
  bus.set_config([&] { auto c = bus.config(); c.timing.margin = 300ms; return c; }());
  std::uint8_t b = 0;
  auto r = bus.read_byte(1, proto::common::kId, b);
  ASSERT_TRUE(r.ok()) << r.message();  // the stale PING reply (no data) must not be taken as the answer
  EXPECT_EQ(b, 1);
}

TEST_F(BusMasterTest, StatusErrorBitsCompleteTheTransactionAndAreCounted) {
  peer.set_script([](const proto::Frame& f, std::optional<Response>) -> std::optional<Response> {
    return Response{status_packet(f.id, proto::error_bit::kOverload | proto::error_bit::kRange)};
  });
  auto bus = make();
  auto r = bus.write_byte(2, proto::mx28::kGoalPosition, 0);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.attempts, 1);  // no retry: the device answered
  EXPECT_TRUE(r.has_device_error());
  EXPECT_EQ(r.error, 0x28);
  EXPECT_EQ(r.message(), "ID 2: status error: range|overload");
  bus.ping(2);
  const auto s = bus.device_stats(2);
  EXPECT_EQ(s.answered, 2u);
  EXPECT_EQ(s.status_errors, 2u);
  EXPECT_EQ(s.error_bits_seen, 0x28);
  EXPECT_EQ(s.error_bit_counts[3], 2u);
  EXPECT_EQ(s.error_bit_counts[5], 2u);
  EXPECT_EQ(s.error_bit_counts[0], 0u);
}

TEST_F(BusMasterTest, ReadReplyWithWrongLengthIsBadReply) {
  peer.set_script([](const proto::Frame& f, std::optional<Response>) -> std::optional<Response> {
    const std::uint8_t one[1] = {5};
    return Response{status_packet(f.id, 0, one)};
  });
  auto bus = make(0);
  std::uint16_t v;
  EXPECT_EQ(bus.read_word(1, proto::mx28::kPresentPosition, v).status, TxStatus::BadReply);
}

TEST_F(BusMasterTest, BroadcastAndSyncWriteWaitForNoReply) {
  peer.add_mx28(1);
  peer.add_mx28(2);
  auto bus = make(2, 500ms);  // a master that waited for a reply would take >= 1 s for the two calls
  const auto t0 = std::chrono::steady_clock::now();
  auto r = bus.write_word(proto::kBroadcastId, proto::mx28::kMovingSpeed, 0);
  EXPECT_TRUE(r.ok());
  const std::uint8_t ids[2] = {1, 2};
  std::uint8_t data[4];
  proto::write_word(data, 1111);
  proto::write_word(data + 2, 2222);
  r = bus.sync_write(proto::mx28::kGoalPosition, 2, ids, data);
  EXPECT_TRUE(r.ok());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 250ms);
  ASSERT_TRUE(peer.wait_for_requests(2, 1s));
  EXPECT_EQ(peer.requests()[0], (Bytes{0xFF, 0xFF, 0xFE, 0x05, 0x03, 0x20, 0x00, 0x00, 0xD9}));
  std::this_thread::sleep_for(10ms);
  EXPECT_EQ(proto::read_word(&peer.table(1)[proto::mx28::kGoalPosition]), 1111);
  EXPECT_EQ(proto::read_word(&peer.table(2)[proto::mx28::kGoalPosition]), 2222);
  EXPECT_EQ(bus.bus_stats().broadcasts, 2u);
  EXPECT_EQ(bus.device_stats(1).sent, 1u);
  EXPECT_TRUE(bus.action().ok());
}

TEST_F(BusMasterTest, InvalidArgumentsAreTyped) {
  auto bus = make();
  EXPECT_EQ(bus.ping(proto::kBroadcastId).status, TxStatus::InvalidArgument);
  std::uint8_t none[1];
  EXPECT_EQ(bus.read(proto::kBroadcastId, 0, none).status, TxStatus::InvalidArgument);
  EXPECT_EQ(bus.read(1, 0, std::span<std::uint8_t>()).status, TxStatus::InvalidArgument);
  EXPECT_EQ(bus.reset(proto::kBroadcastId).status, TxStatus::InvalidArgument);
  BulkRead empty;
  EXPECT_EQ(bus.bulk_read(empty).status, TxStatus::InvalidArgument);
  const proto::BulkReadEntry dup[2] = {{1, 36, 2}, {1, 36, 2}};
  EXPECT_FALSE(BulkRead(dup).valid());
  EXPECT_EQ(peer.request_count(), 0u);
}

// ---- BULK_READ ------------------------------------------------------------------------------------

std::vector<proto::BulkReadEntry> darwin_entries(std::initializer_list<std::uint8_t> servos) {
  std::vector<proto::BulkReadEntry> e{{proto::cm730::kId, proto::cm730::kBulkReadStart, proto::cm730::kBulkReadLength}};
  for (auto id : servos) e.push_back({id, proto::mx28::kBulkReadStart, proto::mx28::kBulkReadLength});
  return e;
}

TEST_F(BusMasterTest, BulkReadAllAnswer) {
  peer.add_cm730();
  for (std::uint8_t id = 1; id <= 3; ++id) {
    peer.add_mx28(id);
    std::uint8_t pos[2];
    proto::write_word(pos, static_cast<std::uint16_t>(1000 + id));
    peer.poke(id, proto::mx28::kPresentPosition, pos);
  }
  auto bus = make();
  const auto entries = darwin_entries({1, 2, 3});
  BulkRead plan(entries);
  ASSERT_TRUE(plan.valid());
  EXPECT_EQ(plan.expected_reply_bytes(), 36u + 3 * 12u);
  for (int cycle = 0; cycle < 3; ++cycle) {
    auto r = bus.bulk_read(plan);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r.answered, 4);
    EXPECT_TRUE(plan.all_answered());
    EXPECT_EQ(plan.first_failed(), -1);
    for (std::uint8_t id = 1; id <= 3; ++id) {
      std::uint16_t pos = 0;
      ASSERT_TRUE(plan.word(id, proto::mx28::kPresentPosition, pos));
      EXPECT_EQ(pos, 1000 + id);
    }
    std::uint16_t accel = 0;
    EXPECT_TRUE(plan.word(proto::cm730::kId, proto::cm730::kAccelZ, accel));
    std::uint8_t dummy;
    EXPECT_FALSE(plan.byte(1, proto::mx28::kGoalPosition, dummy));  // outside the read range
  }
  EXPECT_EQ(peer.requests()[0], Bytes(plan.request_bytes().begin(), plan.request_bytes().end()));
  EXPECT_EQ(bus.device_stats(2).sent, 3u);
  EXPECT_EQ(bus.device_stats(2).answered, 3u);
  EXPECT_EQ(bus.bus_stats().bulk_reads, 3u);
}

TEST_F(BusMasterTest, BulkReadMatchesRepliesByIdNotPosition) {
  peer.add_cm730();
  peer.add_mx28(1);
  peer.add_mx28(2);
  std::uint8_t pos[2];
  proto::write_word(pos, 77);
  peer.poke(2, proto::mx28::kPresentPosition, pos);
  // Send the replies in reverse order.
  peer.set_script([](const proto::Frame& f, std::optional<Response> def) -> std::optional<Response> {
    if (f.code != static_cast<std::uint8_t>(proto::Instruction::BulkRead) || !def) return def;
    std::vector<Bytes> packets;
    const Bytes& b = def->bytes;
    for (std::size_t off = 0; off < b.size(); off += b[off + 3] + 4u)
      packets.emplace_back(b.begin() + off, b.begin() + off + b[off + 3] + 4);
    Response r;
    for (auto it = packets.rbegin(); it != packets.rend(); ++it) r.bytes.insert(r.bytes.end(), it->begin(), it->end());
    return r;
  });
  auto bus = make();
  BulkRead plan(darwin_entries({1, 2}));
  auto r = bus.bulk_read(plan);
  ASSERT_TRUE(r.ok()) << r.message();
  std::uint16_t v = 0;
  ASSERT_TRUE(plan.word(2, proto::mx28::kPresentPosition, v));
  EXPECT_EQ(v, 77);
}

TEST_F(BusMasterTest, BulkReadOneSilentSilencesTheRest) {
  peer.add_cm730();
  peer.add_mx28(1);
  peer.add_mx28(3);  // ID 2 is missing: the peer's chain stops there, as a real bus does
  auto bus = make(2, 100ms);
  BulkRead plan(darwin_entries({1, 2, 3}));
  auto r = bus.bulk_read(plan);
  EXPECT_EQ(r.status, TxStatus::Timeout);
  EXPECT_EQ(r.id, 2);
  EXPECT_EQ(r.attempts, 1);  // bulk reads are not retried
  EXPECT_EQ(r.answered, 2);
  EXPECT_EQ(plan.first_failed(), 2);
  EXPECT_EQ(plan.entry(0).state, BulkEntryState::Answered);
  EXPECT_EQ(plan.entry(1).state, BulkEntryState::Answered);
  EXPECT_EQ(plan.entry(2).state, BulkEntryState::Silent);
  EXPECT_EQ(plan.entry(3).state, BulkEntryState::SilentChained);
  EXPECT_FALSE(plan.all_answered());
  EXPECT_NE(r.message().find("ID 2: no reply within"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("2 of 4 answered"), std::string::npos) << r.message();
  EXPECT_EQ(bus.device_stats(2).timeouts, 1u);
  EXPECT_EQ(bus.device_stats(3).timeouts, 1u);
  EXPECT_EQ(bus.device_stats(1).answered, 1u);
  std::uint16_t v;
  EXPECT_FALSE(plan.word(3, proto::mx28::kPresentPosition, v));
}

TEST_F(BusMasterTest, BulkReadRepliesCarryingErrorBits) {
  peer.add_cm730();
  peer.add_mx28(1);
  peer.add_mx28(2);
  peer.set_script([](const proto::Frame& f, std::optional<Response> def) -> std::optional<Response> {
    if (f.code != static_cast<std::uint8_t>(proto::Instruction::BulkRead) || !def) return def;
    // Re-encode ID 1's packet with the overheating bit.
    Bytes& b = def->bytes;
    for (std::size_t off = 0; off < b.size(); off += b[off + 3] + 4u) {
      if (b[off + 2] != 1) continue;
      b[off + 4] = proto::error_bit::kOverheating;
      const std::size_t len = b[off + 3] + 4u;
      b[off + len - 1] = proto::checksum(std::span(b).subspan(off + 2, len - 3));
    }
    return def;
  });
  auto bus = make();
  BulkRead plan(darwin_entries({1, 2}));
  auto r = bus.bulk_read(plan);
  EXPECT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r.error, proto::error_bit::kOverheating);
  EXPECT_EQ(plan.entry(1).state, BulkEntryState::Answered);
  EXPECT_EQ(plan.entry(1).error, proto::error_bit::kOverheating);
  EXPECT_EQ(plan.entry(2).error, 0);
  EXPECT_EQ(bus.device_stats(1).error_bit_counts[2], 1u);
  EXPECT_EQ(bus.device_stats(1).status_errors, 1u);
}

TEST_F(BusMasterTest, BulkReadCorruptEntry) {
  peer.add_cm730();
  peer.add_mx28(1);
  peer.add_mx28(2);
  peer.set_script([](const proto::Frame& f, std::optional<Response> def) -> std::optional<Response> {
    if (f.code != static_cast<std::uint8_t>(proto::Instruction::BulkRead) || !def) return def;
    Bytes& b = def->bytes;
    for (std::size_t off = 0; off < b.size(); off += b[off + 3] + 4u)
      if (b[off + 2] == 1) b[off + b[off + 3] + 3] ^= 0x55;  // break ID 1's checksum
    return def;
  });
  auto bus = make(0, 100ms);
  BulkRead plan(darwin_entries({1, 2}));
  auto r = bus.bulk_read(plan);
  EXPECT_EQ(r.status, TxStatus::Corrupt);
  EXPECT_EQ(r.id, 1);
  EXPECT_EQ(plan.entry(1).state, BulkEntryState::Corrupt);
  EXPECT_EQ(plan.entry(2).state, BulkEntryState::Answered);  // it did answer: matched by ID
  EXPECT_EQ(bus.device_stats(1).corrupt, 1u);
}

// The per-period exchange of darwin-walk: the same packets, results and statistics as sync_write()
// followed by bulk_read(), in one link write.
TEST_F(BusMasterTest, SyncWriteBulkReadIsTheTwoCallsInOneWrite) {
  peer.add_cm730();
  for (std::uint8_t id = 1; id <= 3; ++id) peer.add_mx28(id);
  const std::uint8_t ids[3] = {1, 2, 3};
  std::uint8_t data[3 * 2];
  for (int i = 0; i < 3; ++i) proto::write_word(data + 2 * i, static_cast<std::uint16_t>(1500 + i));
  BulkRead plan(darwin_entries({1, 2, 3}));

  auto separate = make();
  ASSERT_TRUE(separate.sync_write(proto::mx28::kGoalPosition, 2, ids, data).ok());
  ASSERT_TRUE(separate.bulk_read(plan).ok());
  ASSERT_TRUE(peer.wait_for_requests(2, 1s));
  const auto expected = peer.requests();
  peer.clear_requests();
  for (int i = 0; i < 3; ++i) proto::write_word(data + 2 * i, 0);  // reset the goals through the same path
  ASSERT_TRUE(separate.sync_write(proto::mx28::kGoalPosition, 2, ids, data).ok());
  ASSERT_TRUE(peer.wait_for_requests(1, 1s));
  peer.clear_requests();
  for (int i = 0; i < 3; ++i) proto::write_word(data + 2 * i, static_cast<std::uint16_t>(1500 + i));

  auto combined = make();
  darwin::hil::TxResult w;
  int waited = 0;
  std::size_t requests_seen_while_waiting = 0;
  const std::function<void()> while_waiting = [&] {
    ++waited;
    peer.wait_for_requests(2, 1s);  // the request is out before the caller's work runs
    requests_seen_while_waiting = peer.request_count();
  };
  auto r = combined.sync_write_bulk_read(proto::mx28::kGoalPosition, 2, ids, data, plan, w, while_waiting);
  ASSERT_TRUE(w.ok()) << w.message();
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(waited, 1);
  EXPECT_EQ(requests_seen_while_waiting, 2u);
  EXPECT_EQ(peer.requests(), expected);
  EXPECT_EQ(w.id, proto::kBroadcastId);
  EXPECT_EQ(w.instruction, static_cast<std::uint8_t>(proto::Instruction::SyncWrite));
  EXPECT_EQ(r.answered, 4);
  for (std::uint8_t id = 1; id <= 3; ++id) {
    std::uint16_t position = 0;
    EXPECT_EQ(proto::read_word(&peer.table(id)[proto::mx28::kGoalPosition]), 1500 + id - 1);
    EXPECT_TRUE(plan.word(id, proto::mx28::kPresentPosition, position));
  }
  const auto a = separate.bus_stats(), b = combined.bus_stats();
  EXPECT_EQ(b.transactions, 2u);
  EXPECT_EQ(b.broadcasts, 1u);
  EXPECT_EQ(b.bulk_reads, 1u);
  EXPECT_EQ(b.rx_bytes, a.rx_bytes);  // one bulk read each
  for (std::uint8_t id : {std::uint8_t{1}, std::uint8_t{200}, proto::kBroadcastId}) {
    EXPECT_EQ(combined.device_stats(id).answered, separate.device_stats(id).answered) << int(id);
  }
  EXPECT_EQ(combined.device_stats(1).sent, 2u);  // its SYNC_WRITE slice and its bulk entry
  EXPECT_EQ(combined.device_stats(proto::kBroadcastId).sent, 1u);

  // A SYNC_WRITE that cannot be encoded is refused; the BULK_READ still goes out alone.
  peer.clear_requests();
  r = combined.sync_write_bulk_read(proto::mx28::kGoalPosition, 2, ids, std::span(data).first(5), plan, w);
  EXPECT_EQ(w.status, TxStatus::InvalidArgument);
  EXPECT_TRUE(r.ok()) << r.message();
  ASSERT_TRUE(peer.wait_for_requests(1, 1s));
  EXPECT_EQ(peer.requests()[0], Bytes(plan.request_bytes().begin(), plan.request_bytes().end()));
}

TEST_F(BusMasterTest, CyclicTrafficDoesNotAllocateAfterWarmUp) {
  peer.add_cm730();
  for (std::uint8_t id = 1; id <= 4; ++id) peer.add_mx28(id);
  auto bus = make(0, 100ms);
  BulkRead plan(darwin_entries({1, 2, 3, 4}));
  BulkRead broken(darwin_entries({1, 9, 2}));  // ID 9 missing: the silent path too
  const std::uint8_t ids[4] = {1, 2, 3, 4};
  std::uint8_t goals[4 * proto::mx28::kSyncWriteLength] = {};
  ASSERT_TRUE(bus.bulk_read(plan).ok());
  ASSERT_FALSE(bus.bulk_read(broken).ok());
  ASSERT_TRUE(bus.sync_write(proto::mx28::kSyncWriteStart, proto::mx28::kSyncWriteLength, ids, goals).ok());
  std::size_t allocations = 0;
  {
    darwin::hil::test::CountAllocations count;
    for (int i = 0; i < 10; ++i) {
      bus.sync_write(proto::mx28::kSyncWriteStart, proto::mx28::kSyncWriteLength, ids, goals);
      if (!bus.bulk_read(plan).ok()) ++allocations;  // (a failure would show up below anyway)
      darwin::hil::TxResult w;
      if (!bus.sync_write_bulk_read(proto::mx28::kSyncWriteStart, proto::mx28::kSyncWriteLength, ids, goals, plan, w).ok())
        ++allocations;
      std::uint16_t v;
      bus.read_word(1, proto::mx28::kPresentPosition, v);
    }
    bus.bulk_read(broken);
    allocations += count.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(plan.all_answered());
}

TEST_F(BusMasterTest, ConcurrentCallersAreSerialisedAndStatsReadableMeanwhile) {
  peer.add_mx28(1);
  peer.add_mx28(2);
  auto bus = make();
  std::atomic<int> failures{0};
  std::atomic<bool> done{false};
  std::thread reader([&] {
    while (!done) {
      const auto s = bus.device_stats(1);
      if (s.answered > s.sent) ++failures;
    }
  });
  std::vector<std::thread> workers;
  for (std::uint8_t id = 1; id <= 2; ++id)
    workers.emplace_back([&, id] {
      for (int i = 0; i < 50; ++i) {
        std::uint8_t b = 0;
        auto r = bus.read_byte(id, proto::common::kId, b);
        if (!r.ok() || b != id) ++failures;
      }
    });
  for (auto& w : workers) w.join();
  done = true;
  reader.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(bus.device_stats(1).answered, 50u);
  EXPECT_EQ(bus.device_stats(2).answered, 50u);
}

TEST_F(BusMasterTest, VanishedDeviceMidSessionIsALinkErrorNotAHang) {
  peer.add_mx28(1);
  auto bus = make();
  ASSERT_TRUE(bus.ping(1).ok());
  peer.vanish();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = bus.ping(1);
  EXPECT_EQ(r.status, TxStatus::LinkError);
  EXPECT_EQ(r.link, LinkStatus::Disconnected);
  EXPECT_NE(r.message().find("vanished"), std::string::npos) << r.message();
  EXPECT_EQ(r.attempts, 1);  // link errors are not retried
  BulkRead plan(darwin_entries({1}));
  EXPECT_EQ(bus.bulk_read(plan).status, TxStatus::LinkError);
  const auto errors = bus.bus_stats().link_errors;
  const std::uint8_t ids[1] = {1};
  const std::uint8_t goal[2] = {0, 8};
  darwin::hil::TxResult w;
  EXPECT_EQ(bus.sync_write_bulk_read(proto::mx28::kGoalPosition, 2, ids, goal, plan, w).status, TxStatus::LinkError);
  EXPECT_EQ(w.status, TxStatus::LinkError);  // both, as the two separate calls would report
  EXPECT_EQ(bus.bus_stats().link_errors, errors + 2);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_GE(bus.bus_stats().link_errors, 2u);
}

}  // namespace
