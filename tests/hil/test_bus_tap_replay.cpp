// run_tap and Replayer in-process: a BusMaster talks through a tap (an offered pty) to a scripted
// peer; the recording is then replayed against the peer, unchanged and changed.
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <gtest/gtest.h>
#include <string>
#include <thread>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/bus_recording.hpp"
#include "darwin/hil/bus_replay.hpp"
#include "darwin/hil/bus_tap.hpp"
#include "darwin/hil/pty_offer.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "recording_link_options.hpp"
#include "scripted_peer.hpp"

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace hil = darwin::hil;
namespace proto = darwin::protocols;
using darwin::hil::test::Response;
using darwin::hil::test::ScriptedPeer;
using Kind = darwin::hil::ReplyDifference::Kind;

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

using darwin::hil::test::patient;
using darwin::hil::test::quiet;

class TapReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(peer.ok()) << peer.error();
    peer.add_cm730();
    for (std::uint8_t id = 1; id <= 3; ++id) peer.add_mx28(id);
    std::string t = (fs::temp_directory_path() / "hil-tap-XXXXXX").string();
    ASSERT_TRUE(::mkdtemp(t.data()));
    dir = t;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }

  // Taps `session` (run on a BusMaster opened on the offered pty) into `file`; returns how it ended.
  hil::TapResult tap(const std::function<void(hil::BusMaster&)>& session, const std::string& file = "rec.tap",
                     const std::function<void()>& while_tapping = {}) {
    auto robot = hil::SerialLink::open(peer.slave_path(), quiet());
    EXPECT_TRUE(robot.link) << robot.status.message;
    auto offered = hil::PtyOffer::open(dir + "/tap");
    EXPECT_TRUE(offered.offer) << offered.status.message;
    if (!robot.link || !offered.offer) return {};
    hil::RecordingHeader h;
    h.start_utc = hil::utc_now_text();
    h.start_monotonic_ns = hil::monotonic_ns();
    h.host = "pty " + offered.offer->link_path();
    h.robot = peer.slave_path();
    h.baud = 1'000'000;
    std::string error;
    auto writer = hil::RecordingWriter::create(dir + "/" + file, h, error);
    EXPECT_TRUE(writer) << error;
    hil::TapResult result;
    const hil::TapSide host{&offered.offer->link(), offered.offer->master_fd(), offered.offer.get()};
    const hil::TapSide robot_side{robot.link.get(), robot.link->native_handle(), nullptr};
    std::thread tapper([&] { result = hil::run_tap(host, robot_side, *writer, h.start_monotonic_ns, stop); });
    {
      auto client = hil::SerialLink::open(dir + "/tap", quiet());
      EXPECT_TRUE(client.link) << client.status.message;
      if (client.link) {
        hil::BusMaster bus(*client.link, patient());
        session(bus);
      }
      if (while_tapping) while_tapping();
    }  // the host closes the pty: the tap ends
    tapper.join();
    EXPECT_TRUE(writer->finish(result.end_ns, result.message, error)) << error;
    return result;
  }

  hil::Recording load(const std::string& file = "rec.tap") {
    auto r = hil::read_recording(dir + "/" + file);
    EXPECT_TRUE(r.ok()) << r.error;
    return r.recording;
  }

  struct Replayed {
    hil::ReplayReport report;
    std::vector<hil::ReplyDifference> differences;
    std::vector<std::string> lines;
  };
  Replayed replay(const hil::Recording& rec, hil::ReplayOptions options = {}) {
    Replayed out;
    options.reply_wait = 250ms;
    auto link = hil::SerialLink::open(peer.slave_path(), quiet());
    EXPECT_TRUE(link.link) << link.status.message;
    if (!link.link) return out;
    const hil::Replayer replayer(rec);
    out.report = replayer.run(
        *link.link, options,
        [&](const hil::ReplyDifference& d) {
          out.differences.push_back(d);
          out.lines.push_back(replayer.describe(d, options));
        },
        stop);
    return out;
  }

  // One of each instruction darwin-walk uses; writes go before the reads of the same register, so
  // that a replay against the peer (which keeps the written values) reads what the recording read.
  static void walk_like_session(hil::BusMaster& bus) {
    EXPECT_TRUE(bus.ping(proto::cm730::kId).ok());
    EXPECT_TRUE(bus.write_byte(proto::cm730::kId, proto::cm730::kDxlPower, 1).ok());
    std::uint16_t pos = 0;
    EXPECT_TRUE(bus.read_word(1, proto::mx28::kPresentPosition, pos).ok());
    const std::uint8_t ids[] = {1, 2, 3};
    const std::uint8_t goals[] = {0x00, 0x08, 0x10, 0x08, 0x20, 0x08};
    EXPECT_TRUE(bus.sync_write(proto::mx28::kGoalPosition, 2, ids, goals).ok());
    std::vector<proto::BulkReadEntry> entries{{proto::cm730::kId, proto::cm730::kBulkReadStart, 10}};
    for (std::uint8_t id : ids) entries.push_back({id, proto::mx28::kBulkReadStart, proto::mx28::kBulkReadLength});
    hil::BulkRead plan(entries);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(bus.bulk_read(plan).ok());
  }

  ScriptedPeer peer;
  std::string dir;
  volatile std::sig_atomic_t stop = 0;
};

TEST_F(TapReplay, TapForwardsAndRecordsBothWays) {
  const auto result = tap(walk_like_session);
  EXPECT_EQ(result.ending, hil::TapEnding::HostHungUp) << result.message;
  EXPECT_TRUE(contains(result.message, "host hung up")) << result.message;
  EXPECT_EQ(result.host_to_robot.packets, 7u);
  EXPECT_EQ(result.robot_to_host.packets, 3u + 3 * 4u);
  EXPECT_EQ(result.robot_to_host.undecodable_bytes, 0u);
  const auto rec = load();
  ASSERT_TRUE(rec.end);
  EXPECT_TRUE(contains(rec.end->reason, "host hung up"));
  std::size_t host_bytes = 0;
  for (const auto& r : rec.records)
    if (r.direction == hil::Direction::HostToRobot) host_bytes += r.bytes.size();
  EXPECT_EQ(host_bytes, result.host_to_robot.bytes);
  EXPECT_EQ(peer.request_count(), 7u) << "every request reached the robot";
}

TEST_F(TapReplay, ReplayAgainstTheSameBusHasNoDifferences) {
  tap(walk_like_session);
  const auto r = replay(load());
  EXPECT_TRUE(r.report.link.ok()) << r.report.link.message;
  EXPECT_EQ(r.report.differences(), 0u) << (r.lines.empty() ? "" : r.lines.front());
  EXPECT_EQ(r.report.replies_compared, 15u);
  EXPECT_EQ(r.report.replies_expected, 15u);
}

TEST_F(TapReplay, ChangedValueIsReportedByteByByte) {
  tap(walk_like_session);
  std::uint8_t other[2];
  proto::write_word(other, 0x0123);
  peer.poke(2, proto::mx28::kPresentPosition, other);
  const auto r = replay(load());
  ASSERT_EQ(r.report.differing, 3u) << "servo 2's answer to each BULK_READ";
  EXPECT_EQ(r.report.missing + r.report.extra + r.report.undecodable, 0u);
  const auto& d = r.differences.front();
  EXPECT_EQ(d.kind, Kind::Differs);
  ASSERT_GE(d.bytes.size(), 2u);
  EXPECT_EQ(d.bytes[0].offset, 5u);  // first data byte: PRESENT_POSITION low
  EXPECT_EQ(d.bytes[0].got, 0x23);
  EXPECT_TRUE(contains(r.lines.front(), "STATUS id 2 (reply to #")) << r.lines.front();
  EXPECT_TRUE(contains(r.lines.front(), "BULK_READ)")) << r.lines.front();
  EXPECT_TRUE(contains(r.lines.front(), "@5 [PRESENT_POSITION] expected 0x")) << r.lines.front();
  EXPECT_TRUE(contains(r.lines.front(), "got 0x23")) << r.lines.front();
  EXPECT_TRUE(contains(r.lines.front(), "[checksum]")) << r.lines.front();
}

TEST_F(TapReplay, SilentDeviceIsMissingReplies) {
  tap(walk_like_session);
  peer.remove_device(3);
  const auto r = replay(load());
  EXPECT_EQ(r.report.missing, 3u);
  EXPECT_EQ(r.report.differing, 0u);
  ASSERT_FALSE(r.lines.empty());
  EXPECT_TRUE(contains(r.lines.front(), "missing, nothing came within 250 ms; expected FF FF 03")) << r.lines.front();
}

TEST_F(TapReplay, ReplyWhereThereWasNoneIsExtra) {
  tap(walk_like_session);
  peer.set_script([](const proto::Frame& f, std::optional<Response> reply) -> std::optional<Response> {
    if (f.code == static_cast<std::uint8_t>(proto::Instruction::SyncWrite))
      return Response{darwin::hil::test::status_packet(1, 0)};
    return reply;
  });
  const auto r = replay(load());
  EXPECT_EQ(r.report.extra, 1u);
  EXPECT_EQ(r.report.differences(), 1u) << (r.lines.empty() ? "" : r.lines.back());
  ASSERT_EQ(r.lines.size(), 1u);
  EXPECT_TRUE(contains(r.lines.front(), "extra reply after #")) << r.lines.front();
  // The recorded host sent its BULK_READ at once, so the replay listens no longer before sending it too.
  EXPECT_TRUE(contains(r.lines.front(), "(the recording has none here): FF FF 01 02 00 FC")) << r.lines.front();
}

TEST_F(TapReplay, CorruptReplyIsNotAPacket) {
  tap(walk_like_session);
  peer.set_script([](const proto::Frame& f, std::optional<Response> reply) -> std::optional<Response> {
    if (f.code == static_cast<std::uint8_t>(proto::Instruction::Ping) && reply)
      reply->bytes = darwin::hil::test::with_bad_checksum(reply->bytes);
    return reply;
  });
  const auto r = replay(load());
  EXPECT_EQ(r.report.missing, 1u);
  EXPECT_EQ(r.report.undecodable, 1u);
  ASSERT_EQ(r.lines.size(), 2u);
  EXPECT_TRUE(contains(r.lines[1], "6 reply bytes were not packets, the recording had 0")) << r.lines[1];
}

TEST_F(TapReplay, MaxDifferencesStopsTheReplay) {
  tap(walk_like_session);
  peer.remove_device(1);
  hil::ReplayOptions o;
  o.max_differences = 2;
  const auto r = replay(load(), o);
  EXPECT_TRUE(r.report.stopped_early);
  EXPECT_EQ(r.report.differences(), 2u);
}

TEST_F(TapReplay, RobotVanishingEndsTheTap) {
  const auto result = tap([](hil::BusMaster& bus) { EXPECT_TRUE(bus.ping(1).ok()); }, "rec.tap", [&] {
    peer.vanish();
    std::this_thread::sleep_for(300ms);  // the host keeps the pty open: only the robot side went away
  });
  EXPECT_EQ(result.ending, hil::TapEnding::RobotHungUp) << result.message;
  EXPECT_TRUE(contains(result.message, "robot hung up")) << result.message;
  EXPECT_EQ(load().records.size(), 2u);
}

TEST_F(TapReplay, StopFlagEndsTheTap) {
  const auto result = tap([](hil::BusMaster& bus) { EXPECT_TRUE(bus.ping(1).ok()); }, "rec.tap", [&] {
    stop = SIGINT;
    std::this_thread::sleep_for(300ms);
  });
  EXPECT_EQ(result.ending, hil::TapEnding::Interrupted);
}

}  // namespace
