// One control cycle's bus traffic, encoded and parsed: the SYNC_WRITE of D, I, P, goal to 20 servos,
// the BULK_READ request for the CM730 (30 bytes from 24) plus 20 servos (6 bytes from 36), and the 21
// status replies. Reports ns per cycle.
#include <benchmark/benchmark.h>

#include <array>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"
#include "darwin/protocols/stream_parser.hpp"

using namespace darwin::protocols;

namespace {

constexpr int kServos = 20;

struct Cycle {
  std::array<std::uint8_t, kServos> ids{};
  std::array<std::uint8_t, kServos * mx28::kSyncWriteLength> sync_data{};
  std::array<BulkReadEntry, kServos + 1> bulk{};
  Bytes replies;  // what the bus sends back, glued together as it arrives
  Bytes tx;
  StreamParser host{ParserLimits{.max_length = 255, .allow_broadcast_id = false}};
  StreamParser device;

  Cycle() {
    bulk[0] = {cm730::kId, cm730::kBulkReadStart, cm730::kBulkReadLength};
    for (int i = 0; i < kServos; ++i) {
      ids[i] = static_cast<std::uint8_t>(i + 1);
      bulk[i + 1] = {ids[i], mx28::kBulkReadStart, mx28::kBulkReadLength};
    }
    std::array<std::uint8_t, 30> cm_data{};
    encode_status(replies, cm730::kId, 0, cm_data);
    for (int i = 0; i < kServos; ++i) {
      std::array<std::uint8_t, 6> servo{0x00, 0x08, 0x10, 0x00, 0x20, 0x04};
      encode_status(replies, ids[i], 0, servo);
    }
    tx.reserve(512);
  }
};

void BM_ControlCycleEncodeAndParse(benchmark::State& state) {
  Cycle c;
  std::uint16_t goal = 2048;
  std::vector<BulkReadEntry> parsed_entries;
  parsed_entries.reserve(32);
  for (auto _ : state) {
    // Host encodes.
    c.tx.clear();
    ++goal;
    for (int i = 0; i < kServos; ++i) {
      auto* s = &c.sync_data[i * mx28::kSyncWriteLength];
      s[0] = 0, s[1] = 0, s[2] = 32, s[3] = 0;
      write_word(s + 4, static_cast<std::uint16_t>(goal & 0xFFF));
    }
    encode_sync_write(c.tx, mx28::kSyncWriteStart, mx28::kSyncWriteLength, c.ids, c.sync_data);
    encode_bulk_read(c.tx, c.bulk);
    // Device side parses both requests.
    c.device.feed(c.tx);
    for (auto ev = c.device.next(); ev.kind != ParseEvent::Kind::NeedMore; ev = c.device.next()) {
      if (ev.kind != ParseEvent::Kind::Frame) continue;
      if (auto sw = parse_sync_write(ev.frame)) benchmark::DoNotOptimize(sw->slice_for(20));
      else parse_bulk_read(ev.frame, parsed_entries);
    }
    // Host parses the 21 replies and pulls out the values.
    c.host.feed(c.replies);
    unsigned sum = 0;
    for (auto ev = c.host.next(); ev.kind != ParseEvent::Kind::NeedMore; ev = c.host.next())
      if (ev.kind == ParseEvent::Kind::Frame && ev.frame.params.size() >= 2) sum += read_word(ev.frame.params.data());
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["bytes_per_cycle"] = static_cast<double>(c.tx.size() + c.replies.size());
}
BENCHMARK(BM_ControlCycleEncodeAndParse);

}  // namespace

BENCHMARK_MAIN();
