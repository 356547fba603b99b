// Conformance of the real darwin-sim process over a real pty (--plant ideal --clock lockstep): exact
// reply bytes for every instruction and edge case, driven by the hil BusMaster or, where the BusMaster
// cannot express the case (corrupt checksums, garbage, raw timing), by a raw fd.
#include <gtest/gtest.h>

#include <random>
#include <regex>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "sim_process.hpp"

namespace darwin::sim::apptest {
namespace {

namespace cm = protocols::cm730;
namespace mx = protocols::mx28;

const char* kCmPing = "FF FF C8 02 00 35";
const char* kPowerOn = "FF FF C8 04 03 18 01 17";
const char* kCmBulk =
    "FF FF C8 20 00 01 00 E0 03 00 7C 00 00 00 00 00 00 00 00 00 02 00 02 00 02 00 02 00 02 80 02 78 00 02 00 B1";

std::unique_ptr<hil::SerialLink> open_link(const std::string& path) {
  auto r = hil::SerialLink::open(path);
  if (!r.link) throw std::runtime_error("SerialLink::open: " + r.status.message);
  return std::move(r.link);
}

// Generous deadlines: on a loaded machine a reply may be late by milliseconds, and a retried request
// would leave a second reply on the line for the next transaction.
hil::BusMasterConfig master_config() {
  hil::BusMasterConfig c;
  c.timing.margin = std::chrono::milliseconds(150);
  c.retries = 0;
  return c;
}

std::vector<protocols::BulkReadEntry> cm_plus_servos() {
  std::vector<protocols::BulkReadEntry> e{{cm::kId, cm::kBulkReadStart, cm::kBulkReadLength}};
  for (std::uint8_t id = 1; id <= 20; ++id) e.push_back({id, mx::kBulkReadStart, mx::kBulkReadLength});
  return e;
}

TEST(DarwinSimConformance, EveryInstructionExactBytes) {
  SimProcess sim;
  RawPort port(sim.link());
  EXPECT_EQ(port.ask("FF FF C8 02 01 34", 6), kCmPing);                         // PING
  EXPECT_EQ(port.ask("FF FF C8 04 02 00 03 2E", 9), "FF FF C8 05 00 00 73 13 AC");  // READ
  EXPECT_EQ(port.ask(kPowerOn, 6), kCmPing);                                    // WRITE
  EXPECT_EQ(port.ask("FF FF 01 02 01 FB", 6), "FF FF 01 02 00 FC");
  EXPECT_EQ(port.ask("FF FF 13 04 02 02 01 E3", 7), "FF FF 13 03 00 1E CB");
  EXPECT_EQ(port.ask("FF FF 01 04 02 24 02 D2", 8), "FF FF 01 04 00 DC 05 19");
  EXPECT_EQ(port.ask("FF FF 01 05 04 1E 00 08 CF", 6), "FF FF 01 02 00 FC");    // REG_WRITE
  EXPECT_EQ(port.ask_silent("FF FF FE 02 05 FA"), "");                          // ACTION (broadcast)
  EXPECT_EQ(port.ask("FF FF 01 04 02 1E 02 D8", 8), "FF FF 01 04 00 00 08 F2");  // goal now 2048
  EXPECT_EQ(port.ask("FF FF 01 02 05 F7", 6), "FF FF 01 02 40 BC");             // ACTION w/o REG_WRITE
  EXPECT_EQ(port.ask("FF FF C8 04 04 19 01 15", 6), "FF FF C8 02 40 F5");       // CM730: no REG_WRITE
  EXPECT_EQ(port.ask("FF FF C8 02 7F B6", 6), "FF FF C8 02 40 F5");             // unknown
  EXPECT_EQ(port.ask_silent("FF FF FE 0B 83 1A 06 01 00 00 20 00 00 08 2A"), "");  // SYNC_WRITE
  EXPECT_EQ(port.ask("FF FF 03 05 03 1E 64 00 72", 6), "FF FF 03 02 02 F8");    // angle limit
  EXPECT_EQ(port.ask("FF FF C8 04 03 1E 01 11", 6), "FF FF C8 02 08 2D");       // read-only byte
  EXPECT_EQ(port.ask("FF FF C8 04 03 1B 02 13", 6), "FF FF C8 02 08 2D");       // high byte of a word
  EXPECT_EQ(port.ask("FF FF C8 04 02 00 03 2F", 6), "FF FF C8 02 10 25");       // bad checksum
  EXPECT_EQ(port.ask_silent("FF FF C8 02 01 33"), "");                          // corrupt PING
  EXPECT_EQ(port.ask("FF FF FE 06 92 00 1E C8 18 6B", 36), kCmBulk);            // BULK_READ
  EXPECT_EQ(port.ask("FF FF 05 02 06 F2", 6), "FF FF 05 02 00 F8");             // RESET (servo 5)
  EXPECT_EQ(port.ask_silent("FF FF 05 02 01 F7"), "");                          // now ID 1 @ 57600
  EXPECT_EQ(port.ask("FF FF C8 02 06 2F", 6), kCmPing);                         // RESET (CM730)
  EXPECT_EQ(port.ask_silent("FF FF 01 02 01 FB"), "");                          // rail off again
  EXPECT_EQ(port.ask_silent("FF FF 32 02 01 CA"), "");                          // absent ID
}

TEST(DarwinSimConformance, BusMasterDrivesEveryInstruction) {
  SimProcess sim;
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  EXPECT_TRUE(bus.ping(cm::kId).ok());
  EXPECT_EQ(bus.ping(1).status, hil::TxStatus::Timeout);  // rail off
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  EXPECT_TRUE(bus.ping(1).ok());
  std::uint16_t model = 0;
  ASSERT_TRUE(bus.read_word(7, protocols::common::kModelNumber, model).ok());
  EXPECT_EQ(model, mx::kModelNumber);
  ASSERT_TRUE(bus.write_word(7, mx::kGoalPosition, 2048).ok());
  std::uint8_t torque = 0;
  ASSERT_TRUE(bus.read_byte(7, mx::kTorqueEnable, torque).ok());
  EXPECT_EQ(torque, 1);
  const std::uint8_t led[] = {1};
  ASSERT_TRUE(bus.reg_write(8, mx::kLed, led).ok());
  std::uint8_t reg = 0;
  ASSERT_TRUE(bus.read_byte(8, mx::kRegistered, reg).ok());
  EXPECT_EQ(reg, 1);
  EXPECT_TRUE(bus.action().ok());
  std::uint8_t v = 0;
  ASSERT_TRUE(bus.read_byte(8, mx::kLed, v).ok());
  EXPECT_EQ(v, 1);
  const auto bad = bus.write_byte(8, mx::kTorqueEnable, 2);
  EXPECT_TRUE(bad.ok());
  EXPECT_EQ(bad.error, protocols::error_bit::kRange);
  const std::uint8_t ids[] = {1, 2};
  const std::uint8_t data[] = {0x00, 0x08, 0x00, 0x08};
  EXPECT_TRUE(bus.sync_write(mx::kGoalPosition, 2, ids, data).ok());
  std::uint16_t goal = 0;
  ASSERT_TRUE(bus.read_word(2, mx::kGoalPosition, goal).ok());
  EXPECT_EQ(goal, 2048);
  EXPECT_TRUE(bus.reset(9).ok());
  EXPECT_EQ(bus.ping(9).status, hil::TxStatus::Timeout);  // factory ID 1 / 57600 bps
}

TEST(DarwinSimConformance, StatusReturnLevels) {
  SimProcess sim;
  RawPort port(sim.link());
  ASSERT_EQ(port.ask(kPowerOn, 6), kCmPing);
  // Level 1 (the reply to the write itself follows the new level: none).
  EXPECT_EQ(port.ask_silent("FF FF 01 04 03 10 01 E6"), "");
  EXPECT_EQ(port.ask("FF FF 01 04 02 24 02 D2", 8), "FF FF 01 04 00 DC 05 19");
  EXPECT_EQ(port.ask_silent("FF FF 01 04 03 19 01 DD"), "");
  EXPECT_EQ(port.ask("FF FF 01 02 01 FB", 6), "FF FF 01 02 00 FC");
  // Level 0: PING only.
  EXPECT_EQ(port.ask_silent("FF FF 01 04 03 10 00 E7"), "");
  EXPECT_EQ(port.ask_silent("FF FF 01 04 02 24 02 D2"), "");
  EXPECT_EQ(port.ask("FF FF 01 02 01 FB", 6), "FF FF 01 02 00 FC");
  // Back to level 2: the reply to that WRITE already follows the new level.
  EXPECT_EQ(port.ask("FF FF 01 04 03 10 02 E5", 6), "FF FF 01 02 00 FC");
  EXPECT_EQ(port.ask("FF FF 01 04 03 19 00 DE", 6), "FF FF 01 02 00 FC");
  // CM730 at level 1.
  EXPECT_EQ(port.ask_silent("FF FF C8 04 03 10 01 1F"), "");
  EXPECT_EQ(port.ask_silent("FF FF C8 04 03 19 01 16"), "");
  EXPECT_EQ(port.ask("FF FF C8 04 02 19 01 17", 7), "FF FF C8 03 00 01 33");
}

TEST(DarwinSimConformance, BroadcastRules) {
  SimProcess sim;
  RawPort port(sim.link());
  ASSERT_EQ(port.ask(kPowerOn, 6), kCmPing);
  EXPECT_EQ(port.ask_silent("FF FF FE 04 02 00 02 F9"), "");              // broadcast READ
  EXPECT_EQ(port.ask_silent("FF FF FE 05 03 20 00 00 D9"), "");           // broadcast WRITE
  EXPECT_EQ(port.ask_silent("FF FF FE 04 03 19 01 E0"), "");              // LED on, everyone
  EXPECT_EQ(port.ask("FF FF 0C 04 02 19 01 D3", 7), "FF FF 0C 03 00 01 EF");
  // Broadcast PING: only the CM730, after its 200 ms wait.
  port.discard_input();
  port.write_hex("FF FF FE 02 01 FE");
  EXPECT_EQ(protocols::to_hex(port.read_quiet(100ms)), "");  // nothing in the first 100 ms
  EXPECT_EQ(protocols::to_hex(port.read_n(6, 3s)), kCmPing);
  EXPECT_EQ(protocols::to_hex(port.read_quiet(150ms)), "");
}

TEST(DarwinSimConformance, PowerGating) {
  SimProcess sim;
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  for (std::uint8_t id : {1, 10, 20}) EXPECT_EQ(bus.ping(id).status, hil::TxStatus::Timeout) << int(id);
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  for (std::uint8_t id = 1; id <= 20; ++id) EXPECT_TRUE(bus.ping(id).ok()) << int(id);
  ASSERT_TRUE(bus.write_word(4, mx::kGoalPosition, 2048).ok());  // torque on via goal
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 0).ok());
  EXPECT_EQ(bus.ping(4).status, hil::TxStatus::Timeout);
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  std::uint8_t torque = 9;
  ASSERT_TRUE(bus.read_byte(4, mx::kTorqueEnable, torque).ok());
  EXPECT_EQ(torque, 0);  // power-on state
}

TEST(DarwinSimConformance, BulkReadCm730AndTwentyServosInListOrder) {
  SimProcess sim;
  {
    auto link = open_link(sim.link());
    hil::BusMaster bus(*link, master_config());
    ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
    hil::BulkRead plan(cm_plus_servos());
    const auto r = bus.bulk_read(plan);
    ASSERT_TRUE(r.ok()) << r.message();
    ASSERT_EQ(plan.answered_count(), 21u);
    EXPECT_TRUE(plan.all_answered());
    std::uint16_t pos = 0;
    ASSERT_TRUE(plan.word(13, mx::kPresentPosition, pos));
    EXPECT_EQ(pos, 3513);  // sit pose
    std::uint16_t az = 0;
    ASSERT_TRUE(plan.word(cm::kId, cm::kAccelZ, az));
    EXPECT_EQ(az, 640);
  }
  // Exact bytes and order on the wire.
  RawPort port(sim.link());
  protocols::Bytes req;
  const auto entries = cm_plus_servos();
  protocols::encode_bulk_read(req, entries);
  port.discard_input();
  port.write(req);
  const auto bytes = port.read_n(36 + 20 * 12);
  ASSERT_EQ(bytes.size(), 276u);
  EXPECT_EQ(protocols::to_hex(std::span(bytes).first(36)), kCmBulk);
  for (int i = 0; i < 20; ++i) {
    const auto p = std::span(bytes).subspan(36 + 12 * i, 12);
    EXPECT_EQ(p[2], i + 1) << "packet " << i + 1 << " out of list order";
    EXPECT_EQ(p[3], 8);
    EXPECT_EQ(p[11], protocols::checksum(p.subspan(2, 9)));
  }
  EXPECT_EQ(protocols::to_hex(port.read_quiet(100ms)), "");
}

TEST(DarwinSimConformance, SilentServoSilencesTheRestOfTheBulkRead) {
  SimProcess sim({"--silent", "7"});
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  hil::BulkRead plan(cm_plus_servos());
  const auto r = bus.bulk_read(plan);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(plan.answered_count(), 7u);  // CM730 + servos 1..6
  EXPECT_EQ(plan.first_failed(), 7);     // the entry of servo 7
  EXPECT_EQ(plan.entry(7).state, hil::BulkEntryState::Silent);
  for (std::size_t i = 8; i < plan.size(); ++i) EXPECT_EQ(plan.entry(i).state, hil::BulkEntryState::SilentChained) << i;
  EXPECT_EQ(bus.ping(8).status, hil::TxStatus::Ok);
  EXPECT_EQ(bus.ping(7).status, hil::TxStatus::Timeout);
}

TEST(DarwinSimConformance, SurvivesGarbageAndTruncatedPackets) {
  SimProcess sim;
  RawPort port(sim.link());
  std::mt19937 rng(20240613);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int round = 0; round < 200; ++round) {
    protocols::Bytes junk(1 + rng() % 64);
    for (auto& b : junk) b = static_cast<std::uint8_t>(byte(rng));
    if (round % 3 == 0) {  // a truncated real packet
      const auto real = H("FF FF C8 04 02 00 1E 13");
      junk.insert(junk.end(), real.begin(), real.begin() + 1 + static_cast<long>(rng() % 6));
    }
    if (round % 5 == 0) junk.insert(junk.end(), {0xFF, 0xFF, 0xFF, 0xFF});
    port.write(junk);
  }
  std::this_thread::sleep_for(250ms);  // > the 100 ms inter-byte timeout: any partial packet is dropped
  EXPECT_EQ(port.ask("FF FF C8 02 01 34", 6), kCmPing);
  EXPECT_TRUE(sim.process().running());
}

TEST(DarwinSimConformance, ClientsMayReopenTheSlave) {
  SimProcess sim({"-v"});  // verbose: its log is printed if this test fails
  for (int i = 0; i < 5; ++i) {
    RawPort port(sim.link());
    EXPECT_EQ(port.ask("FF FF C8 02 01 34", 6), kCmPing) << "round " << i;
  }
  {
    // A client that leaves without reading its reply must not confuse the next one.
    RawPort port(sim.link());
    port.write_hex("FF FF C8 04 02 00 03 2E");
    std::this_thread::sleep_for(50ms);
  }
  std::this_thread::sleep_for(50ms);
  {
    RawPort port(sim.link());
    EXPECT_EQ(protocols::to_hex(port.read_quiet(100ms)), "");
    port.write_hex("FF FF C8 02 01 34");
    EXPECT_EQ(protocols::to_hex(port.read_n(6)), kCmPing);
  }
  for (int i = 0; i < 3; ++i) {
    auto link = open_link(sim.link());
    hil::BusMaster bus(*link, master_config());
    EXPECT_TRUE(bus.ping(cm::kId).ok());
  }
  EXPECT_TRUE(sim.process().running());
  if (::testing::Test::HasFailure()) std::cerr << sim.process().stderr_text();
}

TEST(DarwinSimConformance, SigtermAndSigintRemoveTheSymlinkAndExitZero) {
  for (int sig : {SIGTERM, SIGINT}) {
    SimProcess sim;
    {
      RawPort port(sim.link());
      EXPECT_EQ(port.ask("FF FF C8 02 01 34", 6), kCmPing);
      sim.process().signal(sig);
      EXPECT_EQ(sim.process().wait(), 0) << sim.process().stderr_text();
    }
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(sim.link()))) << "signal " << sig;
  }
}

TEST(DarwinSimConformance, RefusesToReplaceWhatIsNotItsStaleSymlink) {
  const auto dir = make_temp_dir();
  const auto file = dir / "darwin";
  std::ofstream(file) << "precious\n";
  Process p1(DARWIN_SIM_EXE, {"--pty", file.string(), "--plant", "ideal"}, dir, "p1");
  EXPECT_EQ(p1.wait(), 1);
  const std::string err = p1.stderr_text();
  EXPECT_NE(err.find("refusing to replace"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_TRUE(std::filesystem::is_regular_file(file));

  const auto other = dir / "other";
  std::filesystem::create_symlink("/etc/hostname", other);
  Process p2(DARWIN_SIM_EXE, {"--pty", other.string(), "--plant", "ideal"}, dir, "p2");
  EXPECT_EQ(p2.wait(), 1);
  EXPECT_TRUE(std::filesystem::is_symlink(other));

  // A stale symlink of ours (to a /dev/pts entry that is gone) is replaced.
  const auto stale = dir / "stale";
  std::filesystem::create_symlink("/dev/pts/987654", stale);
  {
    Process p3(DARWIN_SIM_EXE, {"--pty", stale.string(), "--plant", "ideal", "--clock", "lockstep"}, dir, "p3");
    const auto end = Clock::now() + 10s;
    auto target = [&] {
      std::error_code ec;
      return std::filesystem::read_symlink(stale, ec).string();
    };
    while ((target().empty() || target() == "/dev/pts/987654") && Clock::now() < end && p3.running())
      std::this_thread::sleep_for(5ms);
    EXPECT_EQ(target().rfind("/dev/pts/", 0), 0u);
    EXPECT_NE(target(), "/dev/pts/987654");
    {
      RawPort port(stale.string());
      EXPECT_EQ(port.ask("FF FF C8 02 01 34", 6), kCmPing);
    }
    p3.signal(SIGTERM);
    EXPECT_EQ(p3.wait(), 0);
  }
  std::filesystem::remove_all(dir);
}

TEST(DarwinSimConformance, BadArgumentsGiveOneErrorLine) {
  const auto dir = make_temp_dir();
  const std::vector<std::vector<std::string>> cases{
      {},
      {"--pty", (dir / "x").string(), "--plant", "bogus"},
      {"--pty", (dir / "x").string(), "--clock", "sometimes"},
      {"--pty", (dir / "x").string(), "--period", "-1"},
      {"--pty", (dir / "x").string(), "--drop", "1.5"},
      {"--pty", (dir / "x").string(), "--silent", "300"},
      {"--pty", (dir / "x").string(), "--servo-error", "7:overload"},
      {"--pty", (dir / "x").string(), "--faults", (dir / "missing.yaml").string()},
      {"--pty", (dir / "x").string(), "--no-such-option"},
      {"--pty", (dir / "x").string(), "--serial", "/dev/null"},
      {"--pty", (dir / "x").string(), "--plant", "ideal", "--scenario", "s.yaml"},
      {"--pty", (dir / "x").string(), "--mx28-checksum", "maybe"},
      {"--pty", (dir / "x").string(), "--rt-priority", "150"},
      {"--pty", (dir / "x").string(), "--accel-z-sign", "2"},
      {"--pty", (dir / "x").string(), "--gyro-scale", "fast"},
      {"--pty", (dir / "x").string(), "--gyro-zero", "512,512"},
      {"--pty", (dir / "x").string(), "--accel-zero", "517,509,x"},
      {"--pty", (dir / "x").string(), "--accel-zero", "517,509,514,1"},
      {"--pty", (dir / "x").string(), "--accel-zero", "517,509,2000"},
  };
  int i = 0;
  for (const auto& args : cases) {
    Process p(DARWIN_SIM_EXE, args, dir, "bad" + std::to_string(i++));
    EXPECT_EQ(p.wait(), 2) << args.size();
    const std::string err = p.stderr_text();
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(err.rfind("darwin-sim: error: ", 0), 0u) << err;
  }
  std::ofstream(dir / "bad.yaml") << "all:\n  dorp: 1\n";
  Process p(DARWIN_SIM_EXE, {"--pty", (dir / "x").string(), "--faults", (dir / "bad.yaml").string()}, dir, "yaml");
  EXPECT_EQ(p.wait(), 2);
  EXPECT_NE(p.stderr_text().find("bad.yaml:2:3: 'all.dorp': unknown key"), std::string::npos) << p.stderr_text();
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
  std::filesystem::remove_all(dir);
}

// Every bad value is refused while parsing, before anything is opened: exit 2 and one line
// "darwin-sim: error: OPTION: what" naming the option (or the file, line and key for a faults file).
TEST(DarwinSimConformance, EveryBadOptionIsOneLineNamingIt) {
  const auto dir = make_temp_dir();
  std::ofstream(dir / "servo25.yaml") << "events:\n  - {at: 1, servo: 25, error: overload}\n";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--period", "nan"}, "--period: 'nan' is not a number"},
      {{"--period", "0"}, "--period: 0 is out of range [0.01, 10000]"},
      {{"--step", "2000"}, "--step: 2000 is out of range [0.01, 1000]"},
      {{"--baud", "1.5"}, "--baud: '1.5' is not a whole number"},
      {{"--seed", "-1"}, "--seed: '-1' is not a non-negative integer"},
      {{"--seed", "1.5"}, "--seed: '1.5' is not a non-negative integer"},
      {{"--inter-byte-timeout", "0"}, "--inter-byte-timeout: 0 is out of range [0.001, 60000]"},
      {{"--rt-priority", "1.5"}, "--rt-priority: '1.5' is not a whole number"},
      {{"--plant", "bogus"}, "--plant: 'bogus' is not one of ideal, ode"},
      {{"--clock", "sometimes"}, "--clock: 'sometimes' is not one of lockstep, realtime"},
      {{"--gyro-scale", "fast"}, "--gyro-scale: 'fast' is not firmware, older, webots or a number"},
      {{"--gyro-scale", "0"}, "--gyro-scale: 0 is out of range [0.001, 100]"},
      {{"--accel-z-sign", "2"}, "--accel-z-sign: '2' is not one of +1, -1"},
      {{"--gyro-zero", "512,512"}, "--gyro-zero: "},
      {{"--accel-zero", "517,509,x"}, "--accel-zero: 'x' is not a number"},
      {{"--accel-zero", "517,509,2000"}, "--accel-zero: 2000 is out of range [0, 1023]"},
      {{"--adc-noise", "600"}, "--adc-noise: 600 is out of range [0, 511]"},
      {{"--mx28-checksum", "maybe"}, "--mx28-checksum: 'maybe' is not one of reply, like-cm730, silent"},
      {{"--mx28-broadcast-ping", "loud"}, "--mx28-broadcast-ping: 'loud' is not one of silent, answer"},
      {{"--drop", "1.5"}, "--drop: 1.5 is out of range [0, 1]"},
      {{"--drop-id", "7=1.5"}, "--drop-id: 7=1.5: fraction out of range [0, 1]"},
      {{"--drop-id", "7:0.5"}, "--drop-id: expected ID=VALUE (ID 0..253), got '7:0.5'"},
      {{"--ber", "-0.1"}, "--ber: -0.1 is out of range [0, 1]"},
      {{"--ber-id", "300=0.1"}, "--ber-id: expected ID=VALUE (ID 0..253), got '300=0.1'"},
      {{"--delay", "x"}, "--delay: 'x' is not a number"},
      {{"--delay-id", "7=-1"}, "--delay-id: 7=-1: delay in ms out of range [0, 60000]"},
      {{"--silent", "300"}, "--silent: 300 is out of range [0, 253]"},
      {{"--servo-error", "25:overload@1"}, "--servo-error: '25:overload@1': servo ID must be 1..20"},
      {{"--servo-error", "7:melted@1"}, "--servo-error: unknown servo error 'melted'"},
      {{"--power-cut", "-1"}, "--power-cut: -1 is out of range [0, 1000000000]"},
      {{"--ode-iterations", "0"}, "--ode-iterations: 0 is out of range [1, 1000]"},
      {{"--ode-step", "20"}, "--ode-step: 20 is out of range [0.1, 10]"},
      {{"--ode-solver", "fast"}, "--ode-solver: 'fast' is not one of quickstep, dantzig"},
      {{"--ode-threads", "17"}, "--ode-threads: 17 is out of range [1, 16]"},
      {{"--faults", (dir / "servo25.yaml").string()}, "servo25.yaml:2:20: 'events[0].servo': must be in [1, 20], got 25"},
      {{"--faults", dir.string()}, ": cannot open file (it is a directory)"},
  };
  int i = 0;
  for (const auto& [extra, expected] : cases) {
    std::vector<std::string> args{"--pty", (dir / "x").string(), "--plant", "ideal"};
    args.insert(args.end(), extra.begin(), extra.end());
    Process p(DARWIN_SIM_EXE, args, dir, "badopt" + std::to_string(i++));
    EXPECT_EQ(p.wait(), 2) << extra[0];
    const std::string err = p.stderr_text();
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(err.rfind("darwin-sim: error: ", 0), 0u) << err;
    EXPECT_NE(err.find(expected), std::string::npos) << "expected '" << expected << "' in: " << err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
  std::filesystem::remove_all(dir);
}

// The help states the real defaults (it once said 30 ms for --period, whose default is 10).
TEST(DarwinSimConformance, HelpShowsTheRealDefaults) {
  const auto dir = make_temp_dir();
  Process p(DARWIN_SIM_EXE, {"--help"}, dir, "help-defaults");
  EXPECT_EQ(p.wait(), 0);
  const std::string help = p.stdout_text();
  auto line_of = [&help](const std::string& option) {
    const auto at = help.find("  " + option + " ");
    return at == std::string::npos ? std::string() : help.substr(at, help.find('\n', at) - at);
  };
  EXPECT_NE(line_of("--period").find("(default 10)"), std::string::npos) << line_of("--period");
  EXPECT_NE(line_of("--step").find("(default 1)"), std::string::npos) << line_of("--step");
  EXPECT_NE(line_of("--baud").find("(default 1000000)"), std::string::npos) << line_of("--baud");
  EXPECT_NE(line_of("--inter-byte-timeout").find("(default 100)"), std::string::npos) << line_of("--inter-byte-timeout");
  EXPECT_NE(line_of("--adc-noise").find("(default 0)"), std::string::npos) << line_of("--adc-noise");
  std::filesystem::remove_all(dir);
}

TEST(DarwinSimConformance, HelpDocumentsEveryOption) {
  const auto dir = make_temp_dir();
  Process p(DARWIN_SIM_EXE, {"--help"}, dir, "help");
  EXPECT_EQ(p.wait(), 0);
  const std::string help = p.stdout_text();
  for (const char* opt : {"--pty", "--serial", "--baud", "--plant", "--clock", "--period", "--step", "--wire-timing",
                          "--fsr", "--seed", "--inter-byte-timeout", "--verbose", "--rt-priority", "--gyro-scale", "--accel-z-sign",
                          "--gyro-zero", "--accel-zero", "--adc-noise", "--mx28-checksum", "--mx28-broadcast-ping", "--no-torque-on-goal",
                          "--mx28-partial-word-writes", "--mx28-reset-keeps-id", "--faults", "--drop", "--drop-id",
                          "--silent", "--ber", "--ber-id", "--delay", "--delay-id", "--servo-error", "--power-cut",
                          "--scenario", "--log", "--stop-on-fall"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  std::filesystem::remove_all(dir);
}

TEST(DarwinSimConformance, LockstepWithSeededFaultsReplaysExactly) {
  auto capture = [](const std::string& seed) {
    SimProcess sim({"--ber", "0.002", "--drop-id", "3=0.3", "--seed", seed});
    RawPort port(sim.link());
    EXPECT_EQ(port.ask(kPowerOn, 6).size() > 0, true);
    protocols::Bytes req;
    protocols::encode_bulk_read(req, cm_plus_servos());
    protocols::Bytes all;
    for (int i = 0; i < 20; ++i) {
      port.write(req);
      const auto got = port.read_quiet(30ms);  // late bytes simply land in the next chunk: order is kept
      all.insert(all.end(), got.begin(), got.end());
    }
    const auto rest = port.read_quiet(200ms);
    all.insert(all.end(), rest.begin(), rest.end());
    return all;
  };
  const auto a = capture("11"), b = capture("11"), c = capture("12");
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(DarwinSimConformance, LockstepTimeAdvancesPerBulkReadOnly) {
  SimProcess sim;
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  ASSERT_TRUE(bus.write_word(1, mx::kGoalPosition, 2048).ok());
  std::this_thread::sleep_for(100ms);  // wall time passes; simulated time does not
  std::uint16_t pos = 0;
  ASSERT_TRUE(bus.read_word(1, mx::kPresentPosition, pos).ok());
  EXPECT_EQ(pos, 1500);
  hil::BulkRead plan(std::vector<protocols::BulkReadEntry>{{1, mx::kPresentPosition, 2}});
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(bus.bulk_read(plan).ok());
  ASSERT_TRUE(plan.word(1, mx::kPresentPosition, pos));
  // 3 periods of 10 ms at 55 rpm: 3 * 37.5 counts.
  EXPECT_NEAR(pos, 1500 + 3 * 55.0 / 60.0 * 4096 * 0.01, 1.0);
}

TEST(DarwinSimConformance, WireTimingStillAnswersEverything) {
  SimProcess sim({"--wire-timing", "--fsr"});
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  auto entries = cm_plus_servos();
  entries.push_back({protocols::fsr::kLeftFootId, protocols::fsr::kBulkReadStart, protocols::fsr::kBulkReadLength});
  entries.push_back({protocols::fsr::kRightFootId, protocols::fsr::kBulkReadStart, protocols::fsr::kBulkReadLength});
  hil::BulkRead plan(entries);
  const auto r = bus.bulk_read(plan);
  EXPECT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(plan.answered_count(), 23u);
  std::uint8_t x = 0;
  ASSERT_TRUE(plan.byte(protocols::fsr::kLeftFootId, protocols::fsr::kFsrX, x));
  EXPECT_EQ(x, 127);
}

TEST(DarwinSimConformance, FaultsFileAndServoErrorEvent) {
  const auto dir = make_temp_dir();
  const auto faults = dir / "faults.yaml";
  std::ofstream(faults) << "seed: 3\nevents:\n  - {at: 0.05, servo: 2, error: overload}\n";
  SimProcess sim({"--faults", faults.string()});
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  EXPECT_EQ(bus.ping(2).error, 0);
  hil::BulkRead plan(std::vector<protocols::BulkReadEntry>{{2, mx::kPresentPosition, 2}});
  for (int i = 0; i < 5; ++i) bus.bulk_read(plan);  // 50 ms of simulated time
  EXPECT_EQ(plan.entry(0).error, protocols::error_bit::kOverload);
  std::uint16_t limit = 1;
  ASSERT_TRUE(bus.read_word(2, mx::kTorqueLimit, limit).ok());
  EXPECT_EQ(limit, 0);  // overload is in the default shutdown mask
  std::filesystem::remove_all(dir);
}

TEST(DarwinSimConformance, RealtimeClockFollowsTheWallClock) {
  SimProcess sim({"--plant", "ideal", "--clock", "realtime"}, /*ideal_lockstep=*/false);
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  ASSERT_TRUE(bus.write_word(1, mx::kGoalPosition, 2048).ok());
  std::uint16_t pos = 0;
  const auto end = Clock::now() + 5s;
  do {
    std::this_thread::sleep_for(20ms);
    ASSERT_TRUE(bus.read_word(1, mx::kPresentPosition, pos).ok());
  } while (pos != 2048 && Clock::now() < end);
  EXPECT_EQ(pos, 2048);  // 548 counts at 55 rpm: about 0.15 s of simulated (= wall) time
}

// --serial on a tty we control: the slave of a pty the test owns stands in for /dev/ttyUSB0.
TEST(DarwinSimConformance, SerialTransport) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  termios t{};
  const int keep = ::open(slave.c_str(), O_RDWR | O_NOCTTY);  // raw mode before darwin-sim opens it
  ::tcgetattr(keep, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(keep, TCSANOW, &t);
  const auto dir = make_temp_dir();
  {
    Process p(DARWIN_SIM_EXE, {"--serial", slave, "--plant", "ideal", "--clock", "lockstep"}, dir, "serial");
    const auto req = H("FF FF C8 02 01 34");
    protocols::Bytes got;
    const auto end = Clock::now() + 10s;
    while (got.size() < 6 && Clock::now() < end && p.running()) {
      ::write(master, req.data(), req.size());
      pollfd pf{master, POLLIN, 0};
      if (::poll(&pf, 1, 200) > 0) {
        std::uint8_t buf[64];
        const ssize_t n = ::read(master, buf, sizeof buf);
        if (n > 0) got.assign(buf, buf + n);
      }
    }
    EXPECT_EQ(protocols::to_hex(got), kCmPing) << p.stderr_text();
    p.signal(SIGTERM);
    EXPECT_EQ(p.wait(), 0);
  }
  ::close(keep);
  ::close(master);
  std::filesystem::remove_all(dir);
}

#ifdef DARWIN_SIM_TEST_HAVE_ODE
TEST(DarwinSimConformance, OdePlantServesTheSameBus) {
  SimProcess sim({"--plant", "ode", "--clock", "lockstep"}, /*ideal_lockstep=*/false);
  auto link = open_link(sim.link());
  hil::BusMaster bus(*link, master_config());
  EXPECT_TRUE(bus.ping(cm::kId).ok());
  ASSERT_TRUE(bus.write_byte(cm::kId, cm::kDxlPower, 1).ok());
  hil::BulkRead plan(cm_plus_servos());
  const auto r = bus.bulk_read(plan);
  EXPECT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(plan.answered_count(), 21u);
}
#endif

}  // namespace
}  // namespace darwin::sim::apptest
