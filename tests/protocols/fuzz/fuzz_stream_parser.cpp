// libFuzzer target: arbitrary bytes in arbitrary chunks must never crash the parser, every frame it
// yields must be self-consistent, and every input byte must be accounted for (frame or drop).
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "darwin/protocols/packet.hpp"
#include "darwin/protocols/stream_parser.hpp"

using namespace darwin::protocols;

namespace {
void check(bool ok) {
  if (!ok) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  const bool status_mode = data[0] & 0x80;
  StreamParser parser(ParserLimits{.max_length = static_cast<std::uint8_t>(status_mode ? 250 : 255),
                                   .allow_broadcast_id = !status_mode,
                                   .capacity = 1024});
  std::size_t accounted = 0;
  std::vector<BulkReadEntry> entries;
  auto drain = [&] {
    for (;;) {
      const ParseEvent ev = parser.next();
      if (ev.kind == ParseEvent::Kind::NeedMore) return;
      if (ev.kind == ParseEvent::Kind::Dropped) {
        check(ev.dropped_bytes > 0);
        accounted += ev.dropped_bytes;
        continue;
      }
      const Frame& f = ev.frame;
      check(f.raw.size() >= kMinPacketSize && f.raw.size() == f.params.size() + kMinPacketSize);
      check(f.raw[0] == 0xFF && f.raw[1] == 0xFF && f.raw[2] != 0xFF);
      check(checksum(f.raw.subspan(2, f.raw.size() - 3)) == f.raw.back());
      accounted += f.raw.size();
      // The typed decoders must accept or reject, never read out of bounds.
      (void)parse_read(f);
      (void)parse_write(f);
      if (auto sw = parse_sync_write(f)) (void)sw->slice_for(1);
      (void)parse_bulk_read(f, entries);
    }
  };
  for (std::size_t off = 1; off < size; off += chunk) {
    const std::size_t n = off + chunk <= size ? chunk : size - off;
    parser.feed(std::span(data + off, n));
    drain();
  }
  accounted += parser.abandon_partial();
  check(accounted == size - 1);
  return 0;
}
