// Bus-level semantics: BULK_READ chaining, FSR boards, receive state machine, timing, lockstep clock,
// fault injection (docs/dynamixel-cm730-mx28.md §1.6, §2, §7).
#include "bus_test_util.hpp"

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/units.hpp"

namespace darwin::sim::test {
namespace {

namespace mx = protocols::mx28;
namespace cm = protocols::cm730;

const char* kSitBulk[20] = {
    "FF FF 01 08 00 DC 05 00 00 00 00 15", "FF FF 02 08 00 D5 09 00 00 00 00 17",
    "FF FF 03 08 00 2A 07 00 00 00 00 C3", "FF FF 04 08 00 EB 08 00 00 00 00 00",
    "FF FF 05 08 00 4C 09 00 00 00 00 9D", "FF FF 06 08 00 AE 06 00 00 00 00 3D",
    "FF FF 07 08 00 FB 07 00 00 00 00 EE", "FF FF 08 08 00 F1 07 00 00 00 00 F7",
    "FF FF 09 08 00 09 08 00 00 00 00 DD", "FF FF 0A 08 00 FB 07 00 00 00 00 EB",
    "FF FF 0B 08 00 FD 04 00 00 00 00 EB", "FF FF 0C 08 00 ED 0A 00 00 00 00 F4",
    "FF FF 0D 08 00 B9 0D 00 00 00 00 24", "FF FF 0E 08 00 3B 02 00 00 00 00 AC",
    "FF FF 0F 08 00 1B 0B 00 00 00 00 C2", "FF FF 10 08 00 D8 04 00 00 00 00 0B",
    "FF FF 11 08 00 1D 08 00 00 00 00 C1", "FF FF 12 08 00 F5 07 00 00 00 00 E9",
    "FF FF 13 08 00 02 08 00 00 00 00 DA", "FF FF 14 08 00 7D 08 00 00 00 00 5E",
};
const char* kCmBulk =
    "FF FF C8 20 00 01 00 E0 03 00 7C 00 00 00 00 00 00 00 00 00 02 00 02 00 02 00 02 00 02 80 02 78 00 02 00 B1";

std::string webots_bulk(std::vector<std::uint8_t> ids_after_cm = {}) {
  std::vector<protocols::BulkReadEntry> e{{cm::kId, cm::kBulkReadStart, cm::kBulkReadLength}};
  if (ids_after_cm.empty())
    for (std::uint8_t id = 1; id <= 20; ++id) ids_after_cm.push_back(id);
  for (auto id : ids_after_cm) e.push_back({id, mx::kBulkReadStart, mx::kBulkReadLength});
  protocols::Bytes req;
  protocols::encode_bulk_read(req, e);
  return protocols::to_hex(req);
}

TEST_F(BusTest, BulkReadCm730PlusAllServosInListOrder) {
  power_on();
  const auto r = send(webots_bulk());
  ASSERT_EQ(r.size(), 21u);
  EXPECT_EQ(r[0], kCmBulk);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(r[i + 1], kSitBulk[i]) << "servo " << i + 1;
}

TEST_F(BusTest, BulkReadOrderFollowsTheListNotTheIds) {
  power_on();
  const auto r = send(webots_bulk({5, 2, 19}));
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[1], kSitBulk[4]);
  EXPECT_EQ(r[2], kSitBulk[1]);
  EXPECT_EQ(r[3], kSitBulk[18]);
}

TEST_F(BusTest, BulkReadAbsentIdSilencesEveryoneAfterIt) {
  power_on();
  const auto r = send(webots_bulk({1, 2, 50, 3, 4}));
  ASSERT_EQ(r.size(), 3u);  // CM730, 1, 2
  EXPECT_EQ(r[2], kSitBulk[1]);
  EXPECT_EQ(bus->stats().bulk_silenced, 3u);
}

TEST_F(BusTest, BulkReadUnpoweredServosSilenceTheChainButCm730AnswersFirst) {
  const auto r = send(webots_bulk());
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0],
            "FF FF C8 20 00 00 00 E0 03 00 7C 00 00 00 00 00 00 00 00 00 02 00 02 00 02 00 02 00 02 80 02 78 00 02 00 B2");
}

TEST_F(BusTest, BulkReadCm730LaterInTheListWaitsForItsPredecessor) {
  power_on();
  std::vector<protocols::BulkReadEntry> e{{1, 36, 6}, {cm::kId, 24, 30}, {2, 36, 6}};
  protocols::Bytes req;
  protocols::encode_bulk_read(req, e);
  auto r = send_bytes(req);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], kSitBulk[0]);
  EXPECT_EQ(r[1], kCmBulk);
  EXPECT_EQ(r[2], kSitBulk[1]);
  // Without a CM730 entry the CM730 says nothing.
  req.clear();
  protocols::encode_bulk_read(req, std::vector<protocols::BulkReadEntry>{{1, 36, 6}});
  r = send_bytes(req);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0], kSitBulk[0]);
}

TEST_F(BusTest, BulkReadDuplicateIdUsesFirstEntryOnly) {
  power_on();
  std::vector<protocols::BulkReadEntry> e{{1, 36, 6}, {2, 36, 6}, {1, 30, 2}};
  protocols::Bytes req;
  protocols::encode_bulk_read(req, e);
  const auto r = send_bytes(req);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0], kSitBulk[0]);
  EXPECT_EQ(r[1], kSitBulk[1]);
}

TEST_F(BusTest, BulkReadSilentServoBySeededFault) {
  FaultPlan f;
  f.device(7).drop = 1.0;
  make({}, {}, f);
  power_on();
  const auto r = send(webots_bulk());
  ASSERT_EQ(r.size(), 7u);  // CM730 + servos 1..6
  EXPECT_EQ(r[6], kSitBulk[5]);
  EXPECT_EQ(bus->stats().dropped_replies, 1u);
  // Servo 7 is silent to plain requests too.
  EXPECT_EQ(ask("FF FF 07 02 01 F5"), "");
  EXPECT_EQ(ask("FF FF 08 02 01 F4"), "FF FF 08 02 00 F5");
}

TEST_F(BusTest, BulkReadCorruptedReplyBreaksTheChain) {
  FaultPlan f;
  f.device(3).bit_error_rate = 1.0;  // every bit of servo 3's packets flipped
  make({}, {}, f);
  power_on();
  const auto r = send(webots_bulk());
  ASSERT_EQ(r.size(), 4u);  // CM730, 1, 2 and the garbled 3
  EXPECT_NE(r[3], kSitBulk[2]);
  EXPECT_EQ(bus->stats().corrupted_replies, 1u);
}

TEST_F(BusTest, BulkReadMx28OutOfRangeEntryStillAnswersWithRangeError) {
  power_on();
  std::vector<protocols::BulkReadEntry> e{{1, 70, 10}, {2, 36, 6}};
  protocols::Bytes req;
  protocols::encode_bulk_read(req, e);
  const auto r = send_bytes(req);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0], "FF FF 01 02 08 F4");
  EXPECT_EQ(r[1], kSitBulk[1]);
}

TEST_F(BusTest, FsrBoardsAnswerTheFrameworkBulkReadWorkedPacket) {
  DarwinOptions o;
  o.fsr = true;
  make({}, o);
  EXPECT_EQ(ask("FF FF 70 02 01 8C"), "");  // on the servo rail
  power_on();
  const auto r = send("FF FF FE 0C 92 00 1E C8 18 0A 70 1A 0A 6F 1A 3E");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], kCmBulk);
  EXPECT_EQ(r[1], "FF FF 70 0C 00 02 0E 02 0E 02 0E 02 0E 7F 7F 45");
  EXPECT_EQ(r[2], "FF FF 6F 0C 00 02 0E 02 0E 02 0E 02 0E 7F 7F 46");
  EXPECT_EQ(bus->fsr(Foot::Left)->peek_word(protocols::common::kModelNumber), protocols::fsr::kModelNumber);
  EXPECT_EQ(bus->fsr(Foot::Right)->peek(protocols::common::kVersion), protocols::fsr::kFirmwareVersion);
}

TEST(FsrMapping, CentreOfPressureBytes) {
  EXPECT_EQ(cop_to_fsr_byte(0.0, 0.1, false), 127);
  EXPECT_EQ(cop_to_fsr_byte(0.05, 0.1, false), 254);
  EXPECT_EQ(cop_to_fsr_byte(-0.05, 0.1, false), 0);
  EXPECT_EQ(cop_to_fsr_byte(0.05, 0.1, true), 0);
  EXPECT_EQ(cop_to_fsr_byte(1.0, 0.1, false), 254);  // clamped, never 255
}

TEST_F(BusTest, PacketsForAbsentIdsAreIgnored) {
  power_on();
  EXPECT_EQ(ask("FF FF 32 02 01 CA"), "");
  EXPECT_EQ(bus->stats().ignored_packets, 1u);
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC");
}

TEST_F(BusTest, GarbageAndSplitPacketsAcrossChunks) {
  power_on();
  EXPECT_TRUE(send("00 13 FF 7E FF").empty());       // garbage, ending on a lone FF
  EXPECT_TRUE(send("FF FF 01 02").empty());           // FF FF FF: header shifts by one
  EXPECT_EQ(ask("01 FB"), "FF FF 01 02 00 FC");       // completes within the timeout
  // Two packets in one chunk: both answered, in order.
  const auto r = send("FF FF 01 02 01 FB FF FF C8 02 01 34");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0], "FF FF 01 02 00 FC");
  EXPECT_EQ(r[1], "FF FF C8 02 00 35");
}

TEST_F(BusTest, TruncatedPacketAbandonedAfterInterByteTimeout) {
  EXPECT_TRUE(send("FF FF C8 04 02 00").empty());
  now += 150ms;  // > 100 ms
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");
  EXPECT_EQ(bus->receiver_stats().truncated, 1u);
  // Within the timeout the bytes would have been taken as the rest of the READ.
  EXPECT_TRUE(send("FF FF C8 04 02 00").empty());
  now += 50ms;
  // ... so its first two bytes complete the READ, whose checksum then fails: 0x10 from the CM730.
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 10 25");
}

TEST_F(BusTest, InterByteTimeoutConfigurable) {
  BusConfig c;
  c.inter_byte_timeout = 10ms;
  make(c);
  EXPECT_TRUE(send("FF FF C8 04 02 00").empty());
  now += 20ms;
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");
  EXPECT_TRUE(send("FF FF C8 04").empty());
  EXPECT_TRUE(bus->poll(now + 11ms));
}

TEST_F(BusTest, LengthZeroOrOneResynchronises) {
  EXPECT_TRUE(send("FF FF C8 01").empty());
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");
  EXPECT_EQ(bus->receiver_stats().bad_length, 1u);
}

TEST_F(BusTest, HugeLengthSwallowsFollowingBytesLikeTheFirmware) {
  EXPECT_TRUE(send("FF FF C8 FF").empty());
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "");  // part of the 255-byte body
  now += 200ms;                              // timeout: abandoned
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");
}

TEST_F(BusTest, WireTimingPerReplyAndBulkChain) {
  BusConfig c;
  c.wire_timing = true;
  make(c);
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");
  EXPECT_EQ(out.packets()[0].at - last_sent_at, 60us);  // 6 bytes * 10 bits at 1 Mbps, RDT 0
  power_on();
  now += 10ms;
  ASSERT_EQ(ask("FF FF 01 04 03 05 05 ED"), "FF FF 01 02 00 FC");  // servo 1 RDT = 5 (10 us)
  EXPECT_EQ(out.packets()[0].at - last_sent_at, 70us);
  now += 10ms;
  const auto r = send(webots_bulk({1, 2}));
  ASSERT_EQ(r.size(), 3u);
  const auto p = out.packets();
  EXPECT_EQ(p[0].start, last_sent_at);
  EXPECT_EQ(p[0].at - last_sent_at, 360us);           // 36 bytes
  EXPECT_EQ(p[1].start, p[0].at + 10us);              // servo 1 waits for the CM730, then its RDT
  EXPECT_EQ(p[1].at, p[1].start + 120us);             // 12 bytes
  EXPECT_EQ(p[2].start, p[1].at);
  // A slower CM730 baud stretches every byte.
  ASSERT_EQ(ask("FF FF C8 04 03 04 03 29"), "FF FF C8 02 00 35");
  now += 10ms;
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");
  EXPECT_EQ(out.packets()[0].at - last_sent_at, 120us);  // 500 kbps
}

TEST_F(BusTest, NoWireTimingRepliesAreDueImmediately) {
  power_on();
  const auto r = send(webots_bulk());
  ASSERT_EQ(r.size(), 21u);
  for (const auto& t : out.packets()) EXPECT_EQ(t.at, last_sent_at);
}

TEST_F(BusTest, LockstepAdvancesOnePeriodPerBulkRead) {
  BusConfig c;
  c.lockstep_period_s = 0.01;
  make(c);
  power_on();
  ASSERT_EQ(ask("FF FF 01 05 03 1E 00 08 D0"), "FF FF 01 02 00 FC");
  const double t0 = bus->sim_time_s();
  EXPECT_EQ(ask("FF FF 01 04 02 24 02 D2"), "FF FF 01 04 00 DC 05 19");  // READ: no time passes
  EXPECT_DOUBLE_EQ(bus->sim_time_s(), t0);
  for (int i = 0; i < 5; ++i) send(webots_bulk());
  EXPECT_NEAR(bus->sim_time_s() - t0, 0.05, 1e-12);
  // The bulk read's data reflect the state after the step.
  const auto r = send(webots_bulk({1}));
  ASSERT_EQ(r.size(), 2u);
  const auto bytes = H(r[1]);
  const int pos = bytes[5] | (bytes[6] << 8);
  EXPECT_NEAR(pos, 1500 + 55.0 * 2 * M_PI / 60.0 * 0.06 / protocols::kRadPerServoCount, 1.0);
}

TEST_F(BusTest, FaultDelayAndSeededBitErrorsReplay) {
  FaultPlan f;
  f.seed = 1234;
  f.all.bit_error_rate = 0.01;
  f.device(200).delay = 3ms;
  auto run = [&]() {
    IdealPlant p;
    Bus b(p, {}, {}, f);
    BusOutput o;
    protocols::Bytes all;
    for (int i = 0; i < 50; ++i) {
      o.clear();
      b.receive(H("FF FF C8 04 02 00 20 11"), BusTime(i * 10'000'000), o);
      EXPECT_EQ(o.packets().size(), 1u);
      EXPECT_EQ(o.packets()[0].at, BusTime(i * 10'000'000) + 3ms);
      all.insert(all.end(), o.bytes().begin(), o.bytes().end());
    }
    return std::pair(all, b.stats().corrupted_replies);
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.first, b.first);
  EXPECT_GT(a.second, 0u);  // 50 x 304 bits at 1 %: some replies are hit
  EXPECT_LT(a.second, 50u);
}

TEST_F(BusTest, DropFractionIsSeededAndRoughlyRight) {
  FaultPlan f;
  f.seed = 7;
  f.all.drop = 0.25;
  make({}, {}, f);
  int answered = 0;
  for (int i = 0; i < 400; ++i) answered += ask("FF FF C8 02 01 34").empty() ? 0 : 1;
  EXPECT_GT(answered, 260);
  EXPECT_LT(answered, 340);
}

TEST_F(BusTest, PowerCutEventAtSimulatedTime) {
  FaultPlan f;
  f.power_cuts.push_back({0.25});
  make({}, {}, f);
  power_on();
  bus->advance(0.2);
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC");
  bus->advance(0.1);
  EXPECT_FALSE(bus->cm730().dxl_power());
  EXPECT_FALSE(plant.servo_power());
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "");
  EXPECT_EQ(ask("FF FF C8 04 02 18 01 18"), "FF FF C8 03 00 00 34");  // DXL_POWER reads 0
  power_on();  // the host may switch it on again
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC");
}

TEST_F(BusTest, ServoErrorEventForUnknownServoIsRejected) {
  FaultPlan f;
  f.servo_errors.push_back({1.0, 42, protocols::error_bit::kOverload, std::nullopt});
  EXPECT_THROW(make({}, {}, f), FaultConfigError);
}

}  // namespace
}  // namespace darwin::sim::test

namespace darwin::sim::test {
namespace {

// A plant whose readings the test sets directly.
class ScriptedPlant final : public Plant {
 public:
  void set_servo_power(bool on) override { power = on; }
  void set_servo_command(int i, const ServoCommand& c) override { commands[i] = c; }
  void advance(double dt) override { t += dt; }
  double time_s() const override { return t; }
  ServoState servo_state(int i) const override { return servos[i]; }
  ImuState imu() const override { return {}; }
  FootSensors foot(Foot f) const override { return feet[static_cast<int>(f)]; }
  double supply_voltage_v() const override { return 12.0; }
  std::uint8_t buttons() const override { return button_bits; }
  bool power = false;
  double t = 0;
  std::array<ServoCommand, kServoCount> commands{};
  std::array<ServoState, kServoCount> servos{};
  FootSensors feet[2];
  std::uint8_t button_bits = 0;
};

TEST(BusWithScriptedPlant, PresentSpeedAndLoadCarryTheDirectionBit) {
  ScriptedPlant plant;
  plant.servos[4].position_rad = 0.5;
  plant.servos[4].velocity_rad_s = -1.0;
  plant.servos[4].load_fraction = -0.25;
  plant.servos[5].velocity_rad_s = 2.0;
  plant.servos[5].load_fraction = 0.5;
  DarwinOptions o;
  o.start.dxl_power = true;
  Bus bus(plant, {}, o);
  bus.advance(0.001);
  BusOutput out;
  bus.receive(H("FF FF 05 04 02 24 06 CA"), BusTime(0), out);  // servo 5: position, speed, load
  ASSERT_EQ(out.packets().size(), 1u);
  const auto b = out.bytes(out.packets()[0]);
  EXPECT_EQ(b[5] | (b[6] << 8), protocols::radians_to_servo_counts(0.5));
  EXPECT_EQ(b[7] | (b[8] << 8), protocols::kDirectionBit | protocols::rad_per_s_to_present_speed(1.0));
  EXPECT_EQ(b[9] | (b[10] << 8), protocols::kDirectionBit | 250);
  EXPECT_EQ(bus.servo(6).peek_word(mx::kPresentSpeed), protocols::rad_per_s_to_present_speed(2.0));
  EXPECT_EQ(bus.servo(6).peek_word(mx::kPresentLoad), 500);
}

TEST(BusWithScriptedPlant, FsrNoLoadAndCentreOfPressure) {
  ScriptedPlant plant;
  plant.feet[0].loaded = false;  // right foot in the air
  plant.feet[1].loaded = true;   // left foot: CoP 2 cm forward, centred sideways
  plant.feet[1].cop_x_m = 0.02;
  plant.feet[1].fsr_newton = {1.0, 2.0, 3.0, 4.0};
  DarwinOptions o;
  o.fsr = true;
  o.start.dxl_power = true;
  Bus bus(plant, {}, o);
  bus.advance(0.001);
  BusOutput out;
  bus.receive(H("FF FF FE 09 92 00 0A 6F 1A 0A 70 1A 3F"), BusTime(0), out);
  ASSERT_EQ(out.packets().size(), 2u);
  EXPECT_EQ(protocols::to_hex(out.bytes(out.packets()[0])), "FF FF 6F 0C 00 00 00 00 00 00 00 00 00 FF FF 86");
  EXPECT_EQ(protocols::to_hex(out.bytes(out.packets()[1])), "FF FF 70 0C 00 E8 03 D0 07 B8 0B A0 0F 7F AF 21");
}

TEST(BusWithScriptedPlant, ButtonFromPlant) {
  ScriptedPlant plant;
  Bus bus(plant);
  plant.button_bits = 0x1;
  bus.advance(0.001);
  BusOutput out;
  bus.receive(H("FF FF C8 04 02 1E 01 12"), BusTime(0), out);
  ASSERT_EQ(out.packets().size(), 1u);
  EXPECT_EQ(protocols::to_hex(out.bytes(out.packets()[0])), "FF FF C8 03 00 01 33");
}

}  // namespace
}  // namespace darwin::sim::test
