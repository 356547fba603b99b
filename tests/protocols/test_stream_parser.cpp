// Property-style tests of the stream parser: thousands of seeded random streams of valid packets,
// garbage, split chunks and glued packets.
#include <gtest/gtest.h>

#include <random>

#include "darwin/protocols/packet.hpp"
#include "darwin/protocols/stream_parser.hpp"

using namespace darwin::protocols;

namespace {

Bytes random_packet(std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255), id(0, 253), nparams(0, 40), kind(0, 1);
  Bytes params(static_cast<std::size_t>(nparams(rng)));
  for (auto& p : params) p = static_cast<std::uint8_t>(byte(rng));
  Bytes out;
  if (kind(rng)) encode_packet(out, static_cast<std::uint8_t>(id(rng)), static_cast<std::uint8_t>(byte(rng) & 0x7F), params);
  else encode_status(out, static_cast<std::uint8_t>(id(rng)), static_cast<std::uint8_t>(byte(rng) & 0x7F), params);
  return out;
}

Bytes random_garbage(std::mt19937& rng, bool allow_ff) {
  std::uniform_int_distribution<int> len(0, 12), byte(0, allow_ff ? 255 : 254);
  Bytes g(static_cast<std::size_t>(len(rng)));
  for (auto& b : g) b = static_cast<std::uint8_t>(byte(rng));
  return g;
}

struct Collected {
  std::vector<Bytes> frames;
  std::size_t frame_bytes = 0, dropped_bytes = 0;
};

void drain(StreamParser& parser, Collected& c) {
  for (;;) {
    auto ev = parser.next();
    if (ev.kind == ParseEvent::Kind::NeedMore) return;
    if (ev.kind == ParseEvent::Kind::Frame) {
      c.frames.emplace_back(ev.frame.raw.begin(), ev.frame.raw.end());
      c.frame_bytes += ev.frame.raw.size();
      // Every frame handed out is internally consistent.
      EXPECT_EQ(ev.frame.raw.size(), ev.frame.params.size() + kMinPacketSize);
      EXPECT_EQ(checksum(ev.frame.raw.subspan(2, ev.frame.raw.size() - 3)), ev.frame.raw.back());
    } else {
      EXPECT_GT(ev.dropped_bytes, 0u);
      c.dropped_bytes += ev.dropped_bytes;
    }
  }
}

// Feeds `stream` in random chunk sizes and collects everything, flushing any tail at the end.
Collected parse_chunked(const Bytes& stream, std::mt19937& rng, std::size_t max_chunk) {
  StreamParser parser;
  Collected c;
  std::uniform_int_distribution<std::size_t> chunk(1, max_chunk);
  for (std::size_t off = 0; off < stream.size();) {
    const std::size_t n = std::min(chunk(rng), stream.size() - off);
    parser.feed(std::span(stream).subspan(off, n));
    off += n;
    drain(parser, c);
  }
  c.dropped_bytes += parser.abandon_partial();
  return c;
}

}  // namespace

TEST(StreamParserProperty, GluedPacketsWithFfFreeGarbageAreAllRecovered) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Bytes> sent;
    Bytes stream;
    const int n = 1 + trial % 8;
    for (int i = 0; i < n; ++i) {
      const Bytes g = random_garbage(rng, false);
      stream.insert(stream.end(), g.begin(), g.end());
      sent.push_back(random_packet(rng));
      stream.insert(stream.end(), sent.back().begin(), sent.back().end());
    }
    const Collected c = parse_chunked(stream, rng, 1 + trial % 17);
    ASSERT_EQ(c.frames, sent) << "trial " << trial << ": " << to_hex(stream);
    EXPECT_EQ(c.frame_bytes + c.dropped_bytes, stream.size());
  }
}

TEST(StreamParserProperty, ArbitraryGarbageNeverLosesBytesAndRarelyLosesPackets) {
  std::mt19937 rng(99);
  std::size_t sent_total = 0, recovered_total = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Bytes> sent;
    Bytes stream;
    for (int i = 0; i < 6; ++i) {
      const Bytes g = random_garbage(rng, true);
      stream.insert(stream.end(), g.begin(), g.end());
      sent.push_back(random_packet(rng));
      stream.insert(stream.end(), sent.back().begin(), sent.back().end());
    }
    const Collected c = parse_chunked(stream, rng, 32);
    // Byte accounting is exact: every input byte is either in a frame or reported dropped.
    ASSERT_EQ(c.frame_bytes + c.dropped_bytes, stream.size()) << "trial " << trial;
    // The sent packets appear, in order, as a subsequence of what was found.
    std::size_t k = 0;
    for (const auto& f : c.frames)
      if (k < sent.size() && f == sent[k]) ++k;
    sent_total += sent.size();
    recovered_total += k;
  }
  // A false header in garbage only swallows a real packet when its own checksum happens to match.
  EXPECT_GE(static_cast<double>(recovered_total) / static_cast<double>(sent_total), 0.99);
}

TEST(StreamParserProperty, ChunkingDoesNotChangeTheResult) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    Bytes stream;
    for (int i = 0; i < 5; ++i) {
      const Bytes g = random_garbage(rng, true);
      stream.insert(stream.end(), g.begin(), g.end());
      const Bytes p = random_packet(rng);
      stream.insert(stream.end(), p.begin(), p.end());
    }
    std::mt19937 a(trial), b(trial + 1);
    const Collected whole = parse_chunked(stream, a, stream.size());
    const Collected bytewise = parse_chunked(stream, b, 1);
    ASSERT_EQ(whole.frames, bytewise.frames) << "trial " << trial;
    EXPECT_EQ(whole.dropped_bytes, bytewise.dropped_bytes);
  }
}

TEST(StreamParser, ReportsWhyItDropped) {
  StreamParser parser;
  Bytes bad_checksum;
  encode_ping(bad_checksum, 1);
  bad_checksum.back() ^= 0x55;
  parser.feed(bad_checksum);
  auto ev = parser.next();
  ASSERT_EQ(ev.kind, ParseEvent::Kind::Dropped);
  EXPECT_EQ(ev.reason, DropReason::BadChecksum);

  parser.reset();
  const Bytes bad_length{0xFF, 0xFF, 0x01, 0x01, 0x00};
  parser.feed(bad_length);
  ev = parser.next();
  ASSERT_EQ(ev.kind, ParseEvent::Kind::Dropped);
  EXPECT_EQ(ev.reason, DropReason::BadLength);

  StreamParser status_parser(ParserLimits{.max_length = 255, .allow_broadcast_id = false});
  const Bytes broadcast_status{0xFF, 0xFF, 0xFE, 0x02, 0x00, 0x01};
  status_parser.feed(broadcast_status);
  ev = status_parser.next();
  ASSERT_EQ(ev.kind, ParseEvent::Kind::Dropped);
  EXPECT_EQ(ev.reason, DropReason::BadId);

  parser.reset();
  const Bytes garbage{0x00, 0x13, 0x37};
  parser.feed(garbage);
  ev = parser.next();
  ASSERT_EQ(ev.kind, ParseEvent::Kind::Dropped);
  EXPECT_EQ(ev.reason, DropReason::Garbage);
  EXPECT_EQ(ev.dropped_bytes, 3u);
  EXPECT_EQ(parser.stats().garbage, 1u);
}

TEST(StreamParser, TripleFfResynchronisesOnTheLastPair) {
  StreamParser parser;
  Bytes stream{0xFF};
  encode_ping(stream, 3);  // FF FF FF 03 02 01 F9
  parser.feed(stream);
  auto ev = parser.next();
  ASSERT_EQ(ev.kind, ParseEvent::Kind::Dropped);
  EXPECT_EQ(ev.dropped_bytes, 1u);
  ev = parser.next();
  ASSERT_EQ(ev.kind, ParseEvent::Kind::Frame);
  EXPECT_EQ(ev.frame.id, 3);
}

TEST(StreamParser, PartialPacketWaitsThenCanBeAbandoned) {
  StreamParser parser;
  Bytes packet;
  encode_read(packet, 1, 36, 2);
  parser.feed(std::span(packet).first(5));
  EXPECT_EQ(parser.next().kind, ParseEvent::Kind::NeedMore);
  EXPECT_EQ(parser.abandon_partial(), 5u);
  EXPECT_EQ(parser.stats().truncated, 1u);
  parser.feed(packet);
  EXPECT_EQ(parser.next().kind, ParseEvent::Kind::Frame);
}

TEST(StreamParser, OverflowDropsOldestAndSaysSo) {
  StreamParser parser(ParserLimits{.capacity = 600});
  const Bytes junk(1000, 0x00);
  parser.feed(junk);
  auto ev = parser.next();
  ASSERT_EQ(ev.kind, ParseEvent::Kind::Dropped);
  EXPECT_EQ(ev.reason, DropReason::Overflow);
  EXPECT_EQ(ev.dropped_bytes, 400u);
  Bytes ping;
  encode_ping(ping, 9);
  parser.feed(ping);
  Collected c;
  drain(parser, c);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0], ping);
}
