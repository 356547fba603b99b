// Bus recordings: the file format (write, read back, every kind of damage), and the packets a
// recording is split into (split_packets, describe_packet).
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <numeric>
#include <sstream>
#include <string>

#include "darwin/hil/bus_recording.hpp"
#include "darwin/hil/recorded_packets.hpp"
#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"

namespace {

namespace fs = std::filesystem;
namespace proto = darwin::protocols;
using darwin::hil::Direction;
using darwin::hil::parse_recording;
using darwin::hil::read_recording;
using darwin::hil::Record;
using darwin::hil::RecordedPacket;
using darwin::hil::Recording;
using darwin::hil::RecordingHeader;
using darwin::hil::RecordingWriter;
using darwin::hil::split_packets;

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

struct TempDir {
  TempDir() {
    std::string t = (fs::temp_directory_path() / "hil-recording-XXXXXX").string();
    path = ::mkdtemp(t.data()) ? t : "";
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return path + "/" + name; }
  std::string path;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RecordingHeader header() {
  RecordingHeader h;
  h.start_utc = "2025-01-31T12:00:00.000000000Z";
  h.start_monotonic_ns = 123456789;
  h.host = "pty /tmp/tap -> /dev/pts/9";
  h.robot = "/dev/ttyUSB0";
  h.baud = 1'000'000;
  return h;
}

proto::Bytes ping(std::uint8_t id) {
  proto::Bytes b;
  proto::encode_ping(b, id);
  return b;
}
proto::Bytes status(std::uint8_t id, std::uint8_t error = 0, proto::Bytes data = {}) {
  proto::Bytes b;
  proto::encode_status(b, id, error, data);
  return b;
}
proto::Bytes concat(proto::Bytes a, const proto::Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// A small recording written by RecordingWriter: PING 1, its reply in two chunks, READ, reply.
std::string write_sample(const TempDir& dir, bool finish = true) {
  const std::string path = dir.file("sample.tap");
  std::string error;
  auto w = RecordingWriter::create(path, header(), error);
  EXPECT_TRUE(w) << error;
  const auto reply = status(1);
  proto::Bytes read;
  proto::encode_read(read, 1, proto::mx28::kPresentPosition, 2);
  EXPECT_TRUE(w->append(1000, Direction::HostToRobot, ping(1), error)) << error;
  EXPECT_TRUE(w->append(2000, Direction::RobotToHost, proto::Bytes(reply.begin(), reply.begin() + 3), error));
  EXPECT_TRUE(w->append(2500, Direction::RobotToHost, proto::Bytes(reply.begin() + 3, reply.end()), error));
  EXPECT_TRUE(w->append(3000, Direction::HostToRobot, read, error));
  EXPECT_TRUE(w->append(4000, Direction::RobotToHost, status(1, 0, {0x00, 0x08}), error));
  EXPECT_EQ(w->records(), 5u);
  if (finish) {
    EXPECT_TRUE(w->finish(5000, "host hung up", error)) << error;
  }
  return path;
}

TEST(BusRecording, WrittenRecordReadsBackExactly) {
  TempDir dir;
  const auto r = read_recording(write_sample(dir));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.recording.header.start_utc, header().start_utc);
  EXPECT_EQ(r.recording.header.start_monotonic_ns, 123456789);
  EXPECT_EQ(r.recording.header.host, header().host);
  EXPECT_EQ(r.recording.header.robot, "/dev/ttyUSB0");
  EXPECT_EQ(r.recording.header.baud, 1'000'000u);
  ASSERT_EQ(r.recording.records.size(), 5u);
  EXPECT_EQ(r.recording.records[0].t_ns, 1000);
  EXPECT_EQ(r.recording.records[0].direction, Direction::HostToRobot);
  EXPECT_EQ(r.recording.records[0].bytes, ping(1));
  EXPECT_EQ(r.recording.records[4].bytes, status(1, 0, {0x00, 0x08}));
  ASSERT_TRUE(r.recording.end);
  EXPECT_EQ(r.recording.end->t_ns, 5000);
  EXPECT_EQ(r.recording.end->reason, "host hung up");
}

TEST(BusRecording, FormatIsTheDocumentedText) {
  TempDir dir;
  const std::string text = slurp(write_sample(dir));
  EXPECT_EQ(text.rfind("darwin-bus-recording 1\nstart_utc 2025-01-31T12:00:00.000000000Z\n"
                       "start_monotonic_ns 123456789\nhost pty /tmp/tap -> /dev/pts/9\nrobot /dev/ttyUSB0\n"
                       "baud 1000000\nrecords\n1000 > ffff010201fb 4580d933\n",
                       0),
            0u)
      << text;
  // The CRC is zlib's crc32 of the line before it: python3 -c "import zlib; print('%08x' % zlib.crc32(b'2000 < ffff01'))"
  EXPECT_TRUE(contains(text, "\n2000 < ffff01 b79f5be5\n")) << text;
  EXPECT_TRUE(text.ends_with("\nend 5000 host hung up\n")) << text;
}

TEST(BusRecording, RecordingWithoutEndLineIsValid) {
  TempDir dir;
  const auto r = read_recording(write_sample(dir, /*finish=*/false));  // a tap that was killed
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.recording.records.size(), 5u);
  EXPECT_FALSE(r.recording.end);
}

TEST(BusRecording, NeverOverwritesAFile) {
  TempDir dir;
  const std::string path = dir.file("precious.tap");
  std::ofstream(path) << "precious\n";
  std::string error;
  EXPECT_FALSE(RecordingWriter::create(path, header(), error));
  EXPECT_TRUE(contains(error, "already exists")) << error;
  EXPECT_EQ(slurp(path), "precious\n");
}

TEST(BusRecording, RefusesPortNamesWithLineBreaks) {
  TempDir dir;
  auto h = header();
  h.robot = "/dev/tty\nrecords";
  std::string error;
  EXPECT_FALSE(RecordingWriter::create(dir.file("x.tap"), h, error));
  EXPECT_TRUE(contains(error, "line break")) << error;
  EXPECT_FALSE(fs::exists(dir.file("x.tap")));
}

// Every kind of damage gives one error naming the file and line; the records before it survive.
TEST(BusRecording, DamageIsReportedWithItsLine) {
  TempDir dir;
  const std::string good = slurp(write_sample(dir));
  struct Case {
    std::string name, text, expect;
  };
  const auto first_record = good.find("1000 >");
  const auto third_record = good.find("2500 <");
  std::vector<Case> cases{
      {"empty", "", "empty file"},
      {"not a recording", "hello\n", ":1: not a bus recording"},
      {"newer version", "darwin-bus-recording 2\n", "version '2'"},
      {"header cut", good.substr(0, first_record - 12), "header"},
      {"record cut", good.substr(0, third_record + 9), ":10: the last record is cut off"},
      {"hex damaged", good.substr(0, third_record + 7) + "x" + good.substr(third_record + 8), ":10: CRC mismatch"},
      {"digit flipped", good.substr(0, third_record + 8) + (good[third_record + 8] == '0' ? "1" : "0") +
                            good.substr(third_record + 9),
       ":10: CRC mismatch"},
      {"junk line", good.substr(0, first_record) + "junk\n" + good.substr(good.find('\n', first_record) + 1),
       ":8: not a record"},
      {"after end", good + "1 > ff 00000000\n", "text after the 'end' line"},
      {"no baud", good.substr(0, good.find("baud")) + "records\n", "no baud line"},
  };
  for (const auto& c : cases) {
    const auto r = parse_recording(c.text, "rec.tap");
    EXPECT_FALSE(r.ok()) << c.name;
    EXPECT_TRUE(contains(r.error, "rec.tap")) << c.name << ": " << r.error;
    EXPECT_TRUE(contains(r.error, c.expect)) << c.name << ": " << r.error;
    EXPECT_EQ(r.error.find('\n'), std::string::npos) << c.name;
    if (c.name == "record cut" || c.name == "hex damaged") {
      EXPECT_TRUE(r.header_ok);
      EXPECT_EQ(r.recording.records.size(), 2u) << c.name;  // what came before the damage
    }
  }
}

TEST(BusRecording, TimeGoingBackwardsIsDamage) {
  TempDir dir;
  const std::string path = dir.file("t.tap");
  std::string error;
  auto w = RecordingWriter::create(path, header(), error);
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->append(2000, Direction::HostToRobot, ping(1), error));
  ASSERT_TRUE(w->append(1000, Direction::RobotToHost, status(1), error));
  w.reset();
  const auto r = read_recording(path);
  EXPECT_TRUE(contains(r.error, ":9: time goes backwards")) << r.error;
}

// A write that fails half-way (here: the file size limit) is cut back to the last complete record.
TEST(BusRecording, FailedWriteLeavesTheFileValid) {
  TempDir dir;
  const std::string path = dir.file("full.tap");
  std::string error;
  auto w = RecordingWriter::create(path, header(), error);
  ASSERT_TRUE(w) << error;
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = static_cast<rlim_t>(fs::file_size(path) + 100);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const proto::Bytes big(40, 0xAB);  // 80 hex digits per record: the second one does not fit
  bool failed = false;
  std::size_t written = 0;
  for (int i = 0; i < 5 && !failed; ++i) {
    if (w->append(1000 + i, Direction::HostToRobot, big, error)) ++written;
    else failed = true;
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);
  ASSERT_TRUE(failed);
  EXPECT_TRUE(contains(error, "write failed")) << error;
  EXPECT_TRUE(contains(error, "last complete record")) << error;
  EXPECT_FALSE(w->append(9999, Direction::HostToRobot, ping(1), error)) << "fails from then on";
  w.reset();
  const auto r = read_recording(path);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.recording.records.size(), written);
}

// ---- split_packets ------------------------------------------------------------------------------

Recording recording_of(std::vector<Record> records) {
  Recording rec;
  rec.header = header();
  rec.records = std::move(records);
  return rec;
}

std::size_t total_bytes(const std::vector<RecordedPacket>& packets) {
  return std::accumulate(packets.begin(), packets.end(), std::size_t{0},
                         [](std::size_t n, const RecordedPacket& p) { return n + p.bytes.size(); });
}

TEST(SplitPackets, PacketsFromChunksInRecordingOrder) {
  TempDir dir;
  const auto r = read_recording(write_sample(dir));
  ASSERT_TRUE(r.ok());
  const auto packets = split_packets(r.recording);
  ASSERT_EQ(packets.size(), 4u);
  EXPECT_EQ(packets[0].number, 1u);
  EXPECT_EQ(packets[0].direction, Direction::HostToRobot);
  EXPECT_EQ(describe_packet(packets[0]), "PING id 1");
  EXPECT_EQ(packets[1].direction, Direction::RobotToHost);
  EXPECT_EQ(packets[1].bytes, status(1));
  EXPECT_EQ(packets[1].t_ns, 2500) << "the time of the chunk that completed it";
  EXPECT_EQ(packets[1].record, 2u);
  EXPECT_EQ(describe_packet(packets[1]), "STATUS id 1 ok");
  EXPECT_EQ(describe_packet(packets[2]), "READ id 1 @36 PRESENT_POSITION len 2");
  EXPECT_EQ(describe_packet(packets[3]), "STATUS id 1 ok: 00 08");
}

TEST(SplitPackets, EveryInstructionIsDescribed) {
  proto::Bytes b, all;
  const std::uint8_t goal[] = {0x00, 0x08};
  proto::encode_write(b, proto::cm730::kId, proto::cm730::kDxlPower, std::span<const std::uint8_t>(goal, 1));
  all = concat(all, b);
  b.clear();
  proto::encode_reg_write(b, 3, proto::mx28::kGoalPosition, goal);
  all = concat(all, b);
  b.clear();
  proto::encode_action(b);
  all = concat(all, b);
  b.clear();
  proto::encode_reset(b, 4);
  all = concat(all, b);
  b.clear();
  const std::uint8_t ids[] = {1, 2}, data[] = {0x00, 0x08, 0xFF, 0x07};
  proto::encode_sync_write(b, proto::mx28::kGoalPosition, 2, ids, data);
  all = concat(all, b);
  b.clear();
  const proto::BulkReadEntry entries[] = {{200, 24, 30}, {1, 36, 6}};
  proto::encode_bulk_read(b, entries);
  all = concat(all, b);
  const auto packets = split_packets(recording_of({{10, Direction::HostToRobot, all},
                                                   {20, Direction::RobotToHost, status(7, 0x20 | 0x08, {0x01})}}));
  ASSERT_EQ(packets.size(), 7u);
  EXPECT_EQ(describe_packet(packets[0]), "WRITE id 200 @24 DXL_POWER: 00");
  EXPECT_EQ(describe_packet(packets[1]), "REG_WRITE id 3 @30 GOAL_POSITION: 00 08");
  EXPECT_EQ(describe_packet(packets[2]), "ACTION id 254 (broadcast)");
  EXPECT_EQ(describe_packet(packets[3]), "RESET id 4");
  EXPECT_EQ(describe_packet(packets[4]), "SYNC_WRITE @30 GOAL_POSITION, 2 bytes x 2 devices: 1=[00 08] 2=[FF 07]");
  EXPECT_EQ(describe_packet(packets[5]), "BULK_READ 2 devices (ID@ADDR/LEN): 200@24/30 1@36/6");
  EXPECT_EQ(describe_packet(packets[6]), "STATUS id 7 error range|overload: 01");
  EXPECT_EQ(darwin::hil::packet_kind_name(packets[4]), "SYNC_WRITE");
}

TEST(SplitPackets, BadBytesStayInTheListAsSuch) {
  auto bad = status(1, 0, {0x10});
  bad.back() ^= 0xFF;  // checksum
  const proto::Bytes garbage{0x00, 0x13, 0x37};
  const auto partial_reply = proto::Bytes{0xFF, 0xFF, 0x02, 0x04, 0x00};
  const auto packets = split_packets(recording_of({
      {10, Direction::HostToRobot, concat(garbage, ping(1))},
      {20, Direction::RobotToHost, concat(bad, status(1))},
      {30, Direction::RobotToHost, partial_reply},
      {40, Direction::HostToRobot, ping(2)},  // the host gave up on the partial reply
      {50, Direction::HostToRobot, proto::Bytes{0xFF, 0xFF, 0x03}},
      {50 + darwin::hil::kInterByteTimeoutNs + 1, Direction::HostToRobot, ping(3)},
      {50 + 2 * darwin::hil::kInterByteTimeoutNs, Direction::RobotToHost, proto::Bytes{0xFF, 0xFF, 0x03}},
  }));
  std::vector<std::string> text;
  for (const auto& p : packets) text.push_back(describe_packet(p));
  const std::vector<std::string> want{
      "undecodable 3 bytes (garbage before header): 00 13 37",
      "PING id 1",
      "undecodable 7 bytes (checksum mismatch): FF FF 01 03 00 10 14",
      "STATUS id 1 ok",
      "incomplete 5 bytes (the host sent again before the rest came): FF FF 02 04 00",
      "PING id 2",
      "incomplete 3 bytes (no more bytes within 100 ms (inter-byte timeout)): FF FF 03",
      "PING id 3",
      "incomplete 3 bytes (the recording ends here): FF FF 03",
  };
  EXPECT_EQ(text, want);
  EXPECT_EQ(total_bytes(packets), 3 + 6 + 7 + 6 + 5 + 6 + 3 + 6 + 3u) << "every recorded byte in exactly one item";
}

TEST(SplitPackets, LargeChunksLoseNothing) {
  proto::Bytes big;
  for (int i = 0; i < 2000; ++i) big = concat(big, ping(static_cast<std::uint8_t>(i % 200)));  // 12 kB in one chunk
  const auto packets = split_packets(recording_of({{1, Direction::HostToRobot, big}}));
  EXPECT_EQ(packets.size(), 2000u);
  EXPECT_EQ(total_bytes(packets), big.size());
}

TEST(SplitPackets, ReplyStartAddressAndRegisterLabels) {
  proto::Bytes b;
  const proto::BulkReadEntry entries[] = {{200, proto::cm730::kBulkReadStart, 30}, {1, 36, 6}};
  proto::encode_bulk_read(b, entries);
  const auto packets = split_packets(recording_of({{1, Direction::HostToRobot, b}}));
  ASSERT_EQ(packets.size(), 1u);
  EXPECT_EQ(darwin::hil::reply_start_address(packets[0], 200), proto::cm730::kBulkReadStart);
  EXPECT_EQ(darwin::hil::reply_start_address(packets[0], 1), 36);
  EXPECT_FALSE(darwin::hil::reply_start_address(packets[0], 2));
  EXPECT_EQ(darwin::hil::register_label(200, proto::cm730::kGyroZ), "GYRO_Z");
  EXPECT_EQ(darwin::hil::register_label(200, proto::cm730::kGyroZ + 1), "GYRO_Z high");
  EXPECT_EQ(darwin::hil::register_label(1, proto::mx28::kPresentPosition), "PRESENT_POSITION");
}

}  // namespace
