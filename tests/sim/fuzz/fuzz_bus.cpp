// libFuzzer target for the emulated bus (sim/bus): arbitrary host traffic goes into a darwin::sim::Bus
// over the ideal plant with every device (CM730, 20 MX-28, optionally both FSR boards), in chunks,
// with time passing and the plant advancing. No I/O. What must hold whatever the host sends:
//   * every status packet is a whole packet: 6..259 bytes, its bytes where the Transmission says,
//     emitted no earlier than the request completed and ending no earlier than it starts;
//   * unless fault injection flipped its bits, it parses with protocols::StreamParser (as a host
//     would parse it) into exactly one frame from the ID the Transmission names, never 0xFE, with
//     no undefined error bit (0x80);
//   * every writable register of every device holds a value its table accepts;
//   * the bus's counters agree with what was fed and what came out.
//
// Input layout (tests/fuzz/README.md): option bytes A, B and F, then records, each a header byte h
// and what it says:
//   h % 4 == 0  raw bytes: the next 1 + h / 4 bytes (1..64), all at the current time
//   h % 4 == 1  a packet framed by this harness: ID, INSTRUCTION, N, then N parameter bytes
//               (N <= 253); FF FF, LENGTH and the checksum are added (h & 4: checksum off by one)
//   h % 4 == 2  time passes (step() below)
//   h % 4 == 3  raw bytes one at a time, 1 + (h / 4) % 16 of them, a gap of (h / 64) * 34 ms
//               before each (0, 34, 68, 102 ms: across the 100 ms inter-byte timeout)
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <span>
#include <vector>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/packet.hpp"
#include "darwin/protocols/stream_parser.hpp"
#include "darwin/sim/bus/bus.hpp"
#include "darwin/sim/bus/ideal_plant.hpp"
#include "fuzz_support.hpp"

using namespace darwin;
using namespace std::chrono_literals;
namespace p = darwin::protocols;

namespace {

constexpr std::size_t kMaxStatusPacket = p::kMinPacketSize + p::kMaxParams;  // 259

struct Input {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t pos = 0;
  bool more() const { return pos < size; }
  std::uint8_t byte() { return pos < size ? data[pos++] : 0; }
  std::span<const std::uint8_t> take(std::size_t n) {
    n = std::min(n, size - pos);
    const auto s = std::span(data + pos, n);
    pos += n;
    return s;
  }
};

sim::FaultPlan fault_plan(std::uint8_t b, std::uint8_t f) {
  sim::FaultPlan plan;
  plan.seed = 1 + f;
  if (b & 0x10) {  // link faults
    plan.all.drop = 0.25 * (f & 3);
    static constexpr double kBer[] = {0.0, 1e-3, 2e-2, 1.0};
    plan.all.bit_error_rate = kBer[(f >> 2) & 3];
    plan.all.delay = std::chrono::milliseconds((f >> 4) & 3);
    if (f & 0x40) plan.device(static_cast<std::uint8_t>(1 + f % 20)).drop = 1.0;
    if (f & 0x80) plan.device(p::cm730::kId).bit_error_rate = 0.5;
  }
  if (b & 0x20) {  // timed events
    plan.servo_errors.push_back({0.01, static_cast<std::uint8_t>(1 + f % 20), p::error_bit::kOverload, 0.05});
    plan.servo_errors.push_back({0.02, static_cast<std::uint8_t>(1 + (f / 20) % 20),
                                 static_cast<std::uint8_t>(p::error_bit::kOverheating | p::error_bit::kInputVoltage),
                                 std::nullopt});
    plan.power_cuts.push_back({0.2 + 0.001 * f});
  }
  return plan;
}

// Every writable register holds a value its table accepts (the firmware validates every WRITE; what
// it sets itself must stay inside the same limits). Not coverage-instrumented: it is the check, not
// the code under test, and the fuzzer need not learn its branches.
__attribute__((no_sanitize("coverage"))) void check_registers(sim::Bus& bus) {
  for (const sim::Device* d : bus.devices()) {
    for (const p::Register& r : d->table().registers) {
      if (r.access != p::Access::ReadWrite) continue;
      const std::uint16_t v = r.size == 2 ? d->peek_word(r.address) : d->peek(r.address);
      DARWIN_FUZZ_CHECK(v >= r.min && v <= r.max);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in{data, size};
  const std::uint8_t a = in.byte(), b = in.byte(), f = in.byte();

  sim::BusConfig config;
  config.wire_timing = a & 0x02;
  if (a & 0x04) config.lockstep_period_s = 0.008;
  sim::DarwinOptions options;
  options.fsr = a & 0x01;
  options.start.dxl_power = a & 0x08;
  options.start.torque_on = a & 0x10;
  static constexpr sim::ChecksumPolicy kPolicies[] = {sim::ChecksumPolicy::Reply, sim::ChecksumPolicy::LikeCm730,
                                                      sim::ChecksumPolicy::Silent, sim::ChecksumPolicy::Reply};
  for (sim::DxlOptions* o : {static_cast<sim::DxlOptions*>(&options.mx28), &options.fsr_firmware}) {
    o->checksum = kPolicies[(a >> 5) & 3];
    o->answer_broadcast_ping = a & 0x80;
    o->allow_partial_word_writes = b & 0x01;
    o->reset_keeps_id_and_baud = b & 0x02;
  }
  options.mx28.torque_on_goal_write = !(b & 0x04);
  if (b & 0x08) {
    options.cm730.adc_noise = f;
    options.cm730.gyro_zero = {512.0 + f / 16.0, 500.5, 530.0};
  }
  if (b & 0x40) options.cm730.imu.accel_z_sign = -1;
  if (b & 0x80) {
    std::array<std::uint16_t, sim::kServoCount> goal{};
    for (std::size_t i = 0; i < goal.size(); ++i) goal[i] = static_cast<std::uint16_t>((f * 131u + i * 977u) % 4096u);
    options.start.goal = goal;
  }

  sim::IdealPlant plant;
  sim::Bus bus(plant, config, options, fault_plan(b, f));
  sim::BusOutput out;
  sim::BusTime now = 1s;
  std::uint64_t bytes_fed = 0, transmissions = 0;
  p::StreamParser parser(p::ParserLimits{.max_length = 255, .allow_broadcast_id = false, .capacity = 1024});
  p::Bytes packet;

  auto receive = [&](std::span<const std::uint8_t> bytes) {
    out.clear();
    const sim::BusTime requested = now;
    bus.receive(bytes, now, out);
    bytes_fed += bytes.size();
    std::size_t offset = 0;
    for (const sim::Transmission& t : out.packets()) {
      ++transmissions;
      DARWIN_FUZZ_CHECK(t.size >= p::kMinPacketSize && t.size <= kMaxStatusPacket);
      DARWIN_FUZZ_CHECK(t.offset == offset);
      offset += t.size;
      DARWIN_FUZZ_CHECK(offset <= out.bytes().size());
      DARWIN_FUZZ_CHECK(t.start >= requested && t.at >= t.start);
      DARWIN_FUZZ_CHECK(t.flipped_bits <= 8 * t.size);
      if (t.flipped_bits) continue;
      const auto bytes = out.bytes(t);
      parser.reset();
      parser.feed(bytes);
      const p::ParseEvent ev = parser.next();
      DARWIN_FUZZ_CHECK(ev.kind == p::ParseEvent::Kind::Frame);
      DARWIN_FUZZ_CHECK(ev.frame.raw.size() == t.size && ev.frame.id == t.id && t.id != p::kBroadcastId);
      DARWIN_FUZZ_CHECK((ev.frame.code & 0x80) == 0);
      DARWIN_FUZZ_CHECK(parser.next().kind == p::ParseEvent::Kind::NeedMore && parser.buffered() == 0);
    }
    DARWIN_FUZZ_CHECK(offset == out.bytes().size());
  };

  // Time passing: c < 16 wire-speed gaps (c * 20 us); c < 40 plant steps of 1..24 ms; c < 56 gaps of
  // 92..107 ms (around the inter-byte timeout) with a poll; above, plant steps of 0.5..4 s.
  auto step = [&](unsigned c) {
    if (c < 16) {
      now += std::chrono::microseconds(20 * c);
    } else if (c < 40) {
      const int ms = static_cast<int>(c) - 15;
      now += std::chrono::milliseconds(ms);
      bus.advance(ms * 1e-3);
    } else if (c < 56) {
      now += std::chrono::milliseconds(92 + (c - 40));
      bus.poll(now);
    } else {
      const double s = 0.5 * (c - 55);
      now += std::chrono::milliseconds(static_cast<int>(s * 1000));
      bus.advance(s);
    }
  };

  for (unsigned record = 1; in.more(); ++record) {
    const std::uint8_t h = in.byte();
    switch (h % 4) {
      case 0:
        receive(in.take(1 + h / 4));
        break;
      case 1: {
        const std::uint8_t id = in.byte(), instruction = in.byte();
        const std::size_t n = std::min<std::size_t>(in.byte(), p::kMaxParams);
        const auto params = in.take(n);
        packet.assign({p::kHeaderByte, p::kHeaderByte, id, static_cast<std::uint8_t>(params.size() + 2), instruction});
        packet.insert(packet.end(), params.begin(), params.end());
        std::uint8_t sum = p::checksum(std::span(packet).subspan(2));
        if (h & 4) ++sum;
        packet.push_back(sum);
        receive(packet);
        break;
      }
      case 2:
        step(h / 4);
        break;
      case 3: {
        const unsigned count = 1 + (h / 4) % 16, gap_ms = (h / 64) * 34;
        for (unsigned i = 0; i < count && in.more(); ++i) {
          now += std::chrono::milliseconds(gap_ms);
          const std::uint8_t one = in.byte();
          receive(std::span(&one, 1));
        }
        break;
      }
    }
    if (record % 32 == 0) check_registers(bus);
  }
  check_registers(bus);

  const sim::BusStats& st = bus.stats();
  DARWIN_FUZZ_CHECK(st.bytes_in == bytes_fed);
  DARWIN_FUZZ_CHECK(st.replies == transmissions);
  DARWIN_FUZZ_CHECK(st.packets == bus.receiver_stats().packets && st.corrupt_packets == bus.receiver_stats().corrupt);
  DARWIN_FUZZ_CHECK(st.corrupted_replies <= st.replies);
  return 0;
}
