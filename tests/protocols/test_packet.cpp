// Golden bytes from dynamixel-cm730-mx28.md §1.3, round trips of every instruction, status flags.
#include <gtest/gtest.h>

#include <array>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"
#include "darwin/protocols/stream_parser.hpp"

using namespace darwin::protocols;

namespace {

Bytes hex(std::initializer_list<int> values) {
  Bytes b;
  for (int v : values) b.push_back(static_cast<std::uint8_t>(v));
  return b;
}

// Parses exactly one frame out of `bytes` (and nothing else).
Frame parse_one(StreamParser& parser, const Bytes& bytes) {
  parser.feed(bytes);
  auto ev = parser.next();
  EXPECT_EQ(ev.kind, ParseEvent::Kind::Frame) << to_hex(bytes);
  EXPECT_EQ(ev.frame.raw.size(), bytes.size());
  return ev.frame;
}

}  // namespace

TEST(PacketGolden, PingId1) {
  Bytes out;
  ASSERT_EQ(encode_ping(out, 1), EncodeStatus::Ok);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB}));
  out.clear();
  encode_status(out, 1, 0);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}));
}

TEST(PacketGolden, PingCm730) {
  Bytes out;
  encode_ping(out, cm730::kId);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xC8, 0x02, 0x01, 0x34}));
  out.clear();
  encode_status(out, cm730::kId, 0);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xC8, 0x02, 0x00, 0x35}));
}

TEST(PacketGolden, Reads) {
  Bytes out;
  encode_read(out, 1, mx28::kPresentPosition, 2);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0x01, 0x04, 0x02, 0x24, 0x02, 0xD2}));
  out.clear();
  encode_read(out, 19, common::kVersion, 1);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0x13, 0x04, 0x02, 0x02, 0x01, 0xE3}));
}

TEST(PacketGolden, Writes) {
  Bytes out;
  const std::array<std::uint8_t, 1> on{1};
  encode_write(out, cm730::kId, cm730::kDxlPower, on);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xC8, 0x04, 0x03, 0x18, 0x01, 0x17}));

  out.clear();
  std::array<std::uint8_t, 2> word{};
  write_word(word.data(), 0x021F);
  encode_write(out, cm730::kId, cm730::kLedHead, word);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xC8, 0x05, 0x03, 0x1A, 0x1F, 0x02, 0xF4}));

  out.clear();
  write_word(word.data(), 0x03E0);
  encode_write(out, cm730::kId, cm730::kLedHead, word);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xC8, 0x05, 0x03, 0x1A, 0xE0, 0x03, 0x32}));

  out.clear();
  write_word(word.data(), 0);
  encode_write(out, kBroadcastId, mx28::kMovingSpeed, word);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xFE, 0x05, 0x03, 0x20, 0x00, 0x00, 0xD9}));
}

TEST(PacketGolden, SyncWriteOneServo) {
  Bytes out;
  const std::array<std::uint8_t, 1> ids{1};
  const std::array<std::uint8_t, 6> data{0, 0, 32, 0, 0x00, 0x08};  // D I P rsv goal=2048
  ASSERT_EQ(encode_sync_write(out, mx28::kSyncWriteStart, mx28::kSyncWriteLength, ids, data), EncodeStatus::Ok);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xFE, 0x0B, 0x83, 0x1A, 0x06, 0x01, 0x00, 0x00, 0x20, 0x00, 0x00, 0x08, 0x2A}));
}

TEST(PacketGolden, BulkReads) {
  Bytes out;
  const std::array cm_only{BulkReadEntry{cm730::kId, cm730::kBulkReadStart, cm730::kBulkReadLength}};
  encode_bulk_read(out, cm_only);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xFE, 0x06, 0x92, 0x00, 0x1E, 0xC8, 0x18, 0x6B}));

  out.clear();
  const std::array with_fsr{BulkReadEntry{cm730::kId, cm730::kBulkReadStart, cm730::kBulkReadLength},
                            BulkReadEntry{fsr::kLeftFootId, fsr::kBulkReadStart, fsr::kBulkReadLength},
                            BulkReadEntry{fsr::kRightFootId, fsr::kBulkReadStart, fsr::kBulkReadLength}};
  encode_bulk_read(out, with_fsr);
  EXPECT_EQ(out, hex({0xFF, 0xFF, 0xFE, 0x0C, 0x92, 0x00, 0x1E, 0xC8, 0x18, 0x0A, 0x70, 0x1A, 0x0A, 0x6F, 0x1A, 0x3E}));
}

TEST(PacketGolden, EveryWorkedPacketParsesBack) {
  const std::array<Bytes, 11> golden{
      hex({0xFF, 0xFF, 0x01, 0x02, 0x01, 0xFB}), hex({0xFF, 0xFF, 0x01, 0x02, 0x00, 0xFC}),
      hex({0xFF, 0xFF, 0xC8, 0x02, 0x01, 0x34}), hex({0xFF, 0xFF, 0xC8, 0x02, 0x00, 0x35}),
      hex({0xFF, 0xFF, 0x01, 0x04, 0x02, 0x24, 0x02, 0xD2}), hex({0xFF, 0xFF, 0x13, 0x04, 0x02, 0x02, 0x01, 0xE3}),
      hex({0xFF, 0xFF, 0xC8, 0x04, 0x03, 0x18, 0x01, 0x17}), hex({0xFF, 0xFF, 0xC8, 0x05, 0x03, 0x1A, 0x1F, 0x02, 0xF4}),
      hex({0xFF, 0xFF, 0xFE, 0x05, 0x03, 0x20, 0x00, 0x00, 0xD9}),
      hex({0xFF, 0xFF, 0xFE, 0x0B, 0x83, 0x1A, 0x06, 0x01, 0x00, 0x00, 0x20, 0x00, 0x00, 0x08, 0x2A}),
      hex({0xFF, 0xFF, 0xFE, 0x0C, 0x92, 0x00, 0x1E, 0xC8, 0x18, 0x0A, 0x70, 0x1A, 0x0A, 0x6F, 0x1A, 0x3E})};
  for (const auto& packet : golden) {
    StreamParser parser;
    const Frame f = parse_one(parser, packet);
    EXPECT_EQ(f.id, packet[2]);
    EXPECT_EQ(f.code, packet[4]);
    EXPECT_EQ(f.params.size(), packet[3] - 2u);
  }
}

TEST(PacketRoundTrip, EveryInstruction) {
  StreamParser parser;
  Bytes out;
  const std::array<std::uint8_t, 3> data{1, 2, 3};

  encode_ping(out, 7);
  auto f = parse_one(parser, out);
  EXPECT_EQ(f.code, static_cast<std::uint8_t>(Instruction::Ping));
  EXPECT_TRUE(f.params.empty());

  out.clear();
  encode_read(out, 7, 36, 6);
  f = parse_one(parser, out);
  auto read = parse_read(f);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->address, 36);
  EXPECT_EQ(read->length, 6);

  for (auto instr : {Instruction::Write, Instruction::RegWrite}) {
    out.clear();
    if (instr == Instruction::Write) encode_write(out, 7, 30, data);
    else encode_reg_write(out, 7, 30, data);
    f = parse_one(parser, out);
    EXPECT_EQ(f.code, static_cast<std::uint8_t>(instr));
    auto w = parse_write(f);
    ASSERT_TRUE(w);
    EXPECT_EQ(w->address, 30);
    EXPECT_EQ(Bytes(w->data.begin(), w->data.end()), Bytes(data.begin(), data.end()));
  }

  for (auto instr : {Instruction::Action, Instruction::Reset}) {
    out.clear();
    if (instr == Instruction::Action) encode_action(out);
    else encode_reset(out, 7);
    f = parse_one(parser, out);
    EXPECT_EQ(f.code, static_cast<std::uint8_t>(instr));
    EXPECT_TRUE(f.params.empty());
  }

  out.clear();
  const std::array<std::uint8_t, 3> ids{1, 2, 200};
  const std::array<std::uint8_t, 6> slices{10, 11, 20, 21, 30, 31};
  encode_sync_write(out, 30, 2, ids, slices);
  f = parse_one(parser, out);
  auto sw = parse_sync_write(f);
  ASSERT_TRUE(sw);
  EXPECT_EQ(sw->device_count(), 3u);
  auto s200 = sw->slice_for(200);
  ASSERT_TRUE(s200);
  EXPECT_EQ((*s200)[0], 30);
  EXPECT_EQ((*s200)[1], 31);
  EXPECT_FALSE(sw->slice_for(5));

  out.clear();
  const std::array entries{BulkReadEntry{200, 24, 30}, BulkReadEntry{1, 36, 6}, BulkReadEntry{200, 0, 2}};
  encode_bulk_read(out, entries);
  f = parse_one(parser, out);
  std::vector<BulkReadEntry> parsed;
  ASSERT_TRUE(parse_bulk_read(f, parsed));
  ASSERT_EQ(parsed.size(), 2u);  // the duplicate 200 keeps only its first entry
  EXPECT_EQ(parsed[0], entries[0]);
  EXPECT_EQ(parsed[1], entries[1]);

  out.clear();
  encode_status(out, 3, error_bit::kOverload | error_bit::kRange, data);
  f = parse_one(parser, out);
  EXPECT_EQ(f.code, error_bit::kOverload | error_bit::kRange);
  EXPECT_EQ(f.params.size(), 3u);
}

TEST(PacketEncode, RejectsImpossiblePackets) {
  Bytes out;
  EXPECT_EQ(encode_ping(out, 0xFF), EncodeStatus::InvalidId);
  EXPECT_EQ(encode_status(out, kBroadcastId, 0), EncodeStatus::InvalidId);
  EXPECT_EQ(encode_write(out, 1, 30, {}), EncodeStatus::InvalidArgument);
  const Bytes too_long(253, 0);
  EXPECT_EQ(encode_write(out, 1, 0, too_long), EncodeStatus::TooManyParams);
  const std::array<std::uint8_t, 1> ids{1};
  const std::array<std::uint8_t, 3> wrong{1, 2, 3};
  EXPECT_EQ(encode_sync_write(out, 30, 2, ids, wrong), EncodeStatus::InvalidArgument);
  const std::vector<BulkReadEntry> many(85, BulkReadEntry{1, 36, 2});
  EXPECT_EQ(encode_bulk_read(out, many), EncodeStatus::TooManyParams);
  EXPECT_TRUE(out.empty()) << "a rejected packet must not leave bytes behind";
}

TEST(PacketDecode, RejectsWrongLayouts) {
  StreamParser parser;
  Bytes out;
  encode_packet(out, 1, static_cast<std::uint8_t>(Instruction::Read), std::array<std::uint8_t, 3>{1, 2, 3});
  EXPECT_FALSE(parse_read(parse_one(parser, out)));
  out.clear();
  encode_packet(out, kBroadcastId, static_cast<std::uint8_t>(Instruction::SyncWrite), std::array<std::uint8_t, 5>{30, 2, 1, 0, 0x10});
  EXPECT_TRUE(parse_sync_write(parse_one(parser, out)));
  out.clear();
  encode_packet(out, kBroadcastId, static_cast<std::uint8_t>(Instruction::SyncWrite), std::array<std::uint8_t, 4>{30, 2, 1, 0});
  EXPECT_FALSE(parse_sync_write(parse_one(parser, out)));
  out.clear();
  encode_packet(out, kBroadcastId, static_cast<std::uint8_t>(Instruction::BulkRead), std::array<std::uint8_t, 3>{0, 2, 1});
  std::vector<BulkReadEntry> entries;
  EXPECT_FALSE(parse_bulk_read(parse_one(parser, out), entries));
}

TEST(StatusFlags, DecodeEncodeAndDescribe) {
  for (int b = 0; b < 256; ++b) EXPECT_EQ(ErrorFlags::decode(static_cast<std::uint8_t>(b)).encode(), b);
  const auto f = ErrorFlags::decode(0x24);
  EXPECT_TRUE(f.overheating);
  EXPECT_TRUE(f.overload);
  EXPECT_FALSE(f.range);
  EXPECT_FALSE(f.instruction);
  EXPECT_EQ(describe_error(0), "none");
  EXPECT_EQ(describe_error(0x24), "overheating|overload");
  EXPECT_EQ(describe_error(error_bit::kInstruction | error_bit::kInputVoltage), "input-voltage|instruction");
  EXPECT_EQ(instruction_name(0x92), "BULK_READ");
  EXPECT_EQ(instruction_name(0x07), "UNKNOWN(0x07)");
}
