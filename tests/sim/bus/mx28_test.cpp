// MX-28 fw 0x1E behaviour behind the CM730 (docs/dynamixel-cm730-mx28.md §1.3, §1.4, §4, §5.4), golden bytes.
#include "bus_test_util.hpp"

#include <cmath>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/units.hpp"

namespace darwin::sim::test {
namespace {

namespace mx = protocols::mx28;

std::string write_hex(std::uint8_t id, std::uint8_t addr, std::vector<std::uint8_t> data) {
  protocols::Bytes req;
  protocols::encode_write(req, id, addr, data);
  return protocols::to_hex(req);
}
std::string word_hex(std::uint8_t id, std::uint8_t addr, std::uint16_t v) {
  return write_hex(id, addr, {static_cast<std::uint8_t>(v & 0xFF), static_cast<std::uint8_t>(v >> 8)});
}

class Mx28Test : public BusTest {
 protected:
  void SetUp() override {
    BusTest::SetUp();
    power_on();
  }
};

TEST_F(Mx28Test, PingWorkedPacket) { EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC"); }

TEST_F(Mx28Test, ReadFirmwareVersionWorkedPacket) {
  EXPECT_EQ(ask("FF FF 13 04 02 02 01 E3"), "FF FF 13 03 00 1E CB");
}

TEST_F(Mx28Test, ReadPresentPositionWorkedPacket) {
  // Ideal plant starts in the "sit down" pose: servo 1 at 1500.
  EXPECT_EQ(ask("FF FF 01 04 02 24 02 D2"), "FF FF 01 04 00 DC 05 19");
}

TEST_F(Mx28Test, DarwinEepromSetup) {
  for (int id = 1; id <= 20; ++id) {
    Mx28& s = bus->servo(id);
    EXPECT_EQ(s.id(), id);
    EXPECT_EQ(s.peek_word(protocols::common::kModelNumber), 29);
    EXPECT_EQ(s.peek(protocols::common::kVersion), 0x1E);
    EXPECT_EQ(s.baud_register(), 1);
    EXPECT_EQ(s.return_delay_register(), 0);
    EXPECT_EQ(s.return_level(), 2);
    EXPECT_EQ(s.peek(mx::kAlarmLed), 36);
    EXPECT_EQ(s.peek(mx::kAlarmShutdown), 36);
    EXPECT_EQ(s.peek(mx::kHighLimitVoltage), 140);
    EXPECT_EQ(s.peek_word(mx::kMaxTorque), 1023);
    EXPECT_EQ(s.peek_word(mx::kTorqueLimit), 1023);  // from MAX_TORQUE at power-up
    EXPECT_EQ(s.peek(mx::kTorqueEnable), 0);
  }
  // §5.4 spot checks.
  EXPECT_EQ(bus->servo(3).peek_word(mx::kCwAngleLimit), 1195);
  EXPECT_EQ(bus->servo(3).peek_word(mx::kCcwAngleLimit), 3584);
  EXPECT_EQ(bus->servo(14).peek_word(mx::kCwAngleLimit), 569);
  EXPECT_EQ(bus->servo(14).peek_word(mx::kCcwAngleLimit), 2116);
  EXPECT_EQ(bus->servo(20).peek_word(mx::kCwAngleLimit), 1764);
  EXPECT_EQ(bus->servo(20).peek_word(mx::kCcwAngleLimit), 2673);
  EXPECT_EQ(bus->servo(1).peek_word(mx::kCcwAngleLimit), 4095);  // stock 4096 is refused
  EXPECT_EQ(bus->servo(19).peek_word(mx::kCcwAngleLimit), 4095);
}

TEST_F(Mx28Test, BroadcastMovingSpeedWorkedPacket) {
  ASSERT_EQ(ask(word_hex(5, mx::kMovingSpeed, 300)), "FF FF 05 02 00 F8");
  EXPECT_TRUE(send("FF FF FE 05 03 20 00 00 D9").empty());
  for (int id = 1; id <= 20; ++id) EXPECT_EQ(bus->servo(id).peek_word(mx::kMovingSpeed), 0);
}

TEST_F(Mx28Test, SyncWriteWorkedPacketAndTorqueOnGoal) {
  EXPECT_TRUE(send("FF FF FE 0B 83 1A 06 01 00 00 20 00 00 08 2A").empty());
  Mx28& s = bus->servo(1);
  EXPECT_EQ(s.peek_word(mx::kGoalPosition), 2048);
  EXPECT_EQ(s.peek(mx::kPGain), 32);
  EXPECT_EQ(s.peek(mx::kTorqueEnable), 1);  // goal write switches torque on
  EXPECT_TRUE(plant.command(0).torque_enabled);
  EXPECT_DOUBLE_EQ(plant.command(0).goal_position_rad, 0.0);
  EXPECT_EQ(bus->servo(2).peek(mx::kTorqueEnable), 0);  // not in the list
}

TEST_F(Mx28Test, SyncWriteFrameworkCycleAllServosAndCm730Slice) {
  std::vector<std::uint8_t> ids, data;
  for (std::uint8_t id = 1; id <= 20; ++id) {
    ids.push_back(id);
    for (std::uint8_t b : {0, 0, 32, 0, 0x00, 0x08}) data.push_back(b);
  }
  protocols::Bytes req;
  ASSERT_EQ(protocols::encode_sync_write(req, mx::kSyncWriteStart, mx::kSyncWriteLength, ids, data),
            protocols::EncodeStatus::Ok);
  EXPECT_EQ(req.size(), 148u);  // §6.2
  EXPECT_TRUE(send_bytes(req).empty());
  for (int id = 1; id <= 20; ++id) EXPECT_EQ(bus->servo(id).peek_word(mx::kGoalPosition), 2048) << id;
}

TEST_F(Mx28Test, GoalOutsideAngleLimitIsClampedWithAngleLimitError) {
  EXPECT_EQ(ask("FF FF 03 05 03 1E 64 00 72"), "FF FF 03 02 02 F8");
  EXPECT_EQ(bus->servo(3).peek_word(mx::kGoalPosition), 1195);
  EXPECT_EQ(ask(word_hex(3, mx::kGoalPosition, 4000)), "FF FF 03 02 02 F8");
  EXPECT_EQ(bus->servo(3).peek_word(mx::kGoalPosition), 3584);
  EXPECT_EQ(ask(word_hex(3, mx::kGoalPosition, 2000)), "FF FF 03 02 00 FA");
  EXPECT_EQ(ask(word_hex(3, mx::kGoalPosition, 4096)), "FF FF 03 02 08 F2");  // register range 0..4095
  EXPECT_EQ(bus->servo(3).peek_word(mx::kGoalPosition), 2000);
}

TEST_F(Mx28Test, WheelModeGoalNotClamped) {
  ASSERT_EQ(ask(write_hex(3, mx::kCwAngleLimit, {0, 0, 0, 0})), "FF FF 03 02 00 FA");
  EXPECT_EQ(ask(word_hex(3, mx::kGoalPosition, 100)), "FF FF 03 02 00 FA");
  EXPECT_EQ(bus->servo(3).peek_word(mx::kGoalPosition), 100);
}

TEST_F(Mx28Test, TorqueOnGoalWriteIsAnOption) {
  DarwinOptions o;
  o.mx28.torque_on_goal_write = false;
  make({}, o);
  power_on();
  EXPECT_EQ(ask("FF FF 01 05 03 1E 00 08 D0"), "FF FF 01 02 00 FC");
  EXPECT_EQ(bus->servo(1).peek(mx::kTorqueEnable), 0);
  EXPECT_FALSE(plant.command(0).torque_enabled);
}

TEST_F(Mx28Test, RegWriteAction) {
  EXPECT_EQ(ask("FF FF 01 05 04 1E 00 08 CF"), "FF FF 01 02 00 FC");
  EXPECT_EQ(bus->servo(1).peek(mx::kRegistered), 1);
  EXPECT_EQ(bus->servo(1).peek_word(mx::kGoalPosition), 1500);  // not yet
  EXPECT_TRUE(send("FF FF FE 02 05 FA").empty());
  EXPECT_EQ(bus->servo(1).peek(mx::kRegistered), 0);
  EXPECT_EQ(bus->servo(1).peek_word(mx::kGoalPosition), 2048);
  EXPECT_EQ(bus->servo(1).peek(mx::kTorqueEnable), 1);
  // ACTION without REG_WRITE: instruction error (unicast), silence (broadcast).
  EXPECT_EQ(ask("FF FF 01 02 05 F7"), "FF FF 01 02 40 BC");
  EXPECT_TRUE(send("FF FF FE 02 05 FA").empty());
}

TEST_F(Mx28Test, RegWriteOutOfRangeNotRegistered) {
  protocols::Bytes req;
  protocols::encode_reg_write(req, 1, mx::kTorqueEnable, std::vector<std::uint8_t>{2});
  EXPECT_EQ(ask(protocols::to_hex(req)), "FF FF 01 02 08 F4");
  EXPECT_EQ(bus->servo(1).peek(mx::kRegistered), 0);
  EXPECT_EQ(ask("FF FF 01 02 05 F7"), "FF FF 01 02 40 BC");
}

TEST_F(Mx28Test, ReadRangeAndMalformed) {
  EXPECT_EQ(ask("FF FF 01 04 02 46 0A A8"), "FF FF 01 02 08 F4");  // 70..79 past the 74-byte table
  EXPECT_EQ(ask("FF FF 01 03 02 24 D5"), "FF FF 01 02 40 BC");     // READ with one parameter
  EXPECT_EQ(ask("FF FF 01 02 7F 7D"), "FF FF 01 02 40 BC");        // unknown instruction
}

TEST_F(Mx28Test, WriteRules) {
  const std::string ok = "FF FF 01 02 00 FC", range = "FF FF 01 02 08 F4";
  EXPECT_EQ(ask(write_hex(1, mx::kPresentPosition, {0, 8})), range);  // read-only
  EXPECT_EQ(ask(write_hex(1, mx::kGoalPosition + 1, {8})), range);     // high byte only
  EXPECT_EQ(ask(write_hex(1, mx::kGoalPosition, {0})), range);         // low byte only
  EXPECT_EQ(ask(write_hex(1, 10, {0})), range);                        // reserved
  EXPECT_EQ(ask(write_hex(1, mx::kTorqueEnable, {2})), range);
  EXPECT_EQ(ask(write_hex(1, mx::kLowLimitVoltage, {49})), range);
  EXPECT_EQ(ask(write_hex(1, mx::kPunch, {0, 0, 0})), range);  // 48..50: past PUNCH into nothing
  EXPECT_EQ(ask("FF FF 01 04 03 19 01 DD"), ok);                // LED
  EXPECT_EQ(bus->servo(1).peek(mx::kLed), 1);
  EXPECT_EQ(ask(write_hex(1, mx::kMaxTorque, {0xFF, 0x0F})), range);  // the installer's 4095: refused
}

TEST_F(Mx28Test, PartialWordWritesAreAnOption) {
  DarwinOptions o;
  o.mx28.allow_partial_word_writes = true;
  make({}, o);
  power_on();
  EXPECT_EQ(ask(write_hex(1, mx::kGoalPosition + 1, {0x08})), "FF FF 01 02 00 FC");
  EXPECT_EQ(bus->servo(1).peek_word(mx::kGoalPosition), 0x08DC);  // low byte kept (1500 = 0x05DC)
  EXPECT_EQ(ask(write_hex(1, mx::kGoalPosition + 1, {0x10})), "FF FF 01 02 08 F4");  // 0x10DC > 4095
}

TEST_F(Mx28Test, LockProtectsEepromUntilPowerCycle) {
  EXPECT_EQ(ask("FF FF 01 04 03 2F 01 C7"), "FF FF 01 02 00 FC");
  EXPECT_EQ(ask("FF FF 01 04 03 05 05 ED"), "FF FF 01 02 08 F4");  // EEPROM refused
  EXPECT_EQ(bus->servo(1).return_delay_register(), 0);
  EXPECT_EQ(ask("FF FF 01 04 03 19 01 DD"), "FF FF 01 02 00 FC");  // RAM fine
  EXPECT_EQ(ask("FF FF 01 04 03 2F 00 C8"), "FF FF 01 02 08 F4");  // cannot unlock
  // Power cycle clears LOCK; EEPROM persists across it.
  ASSERT_EQ(ask("FF FF C8 04 03 18 00 18"), "FF FF C8 02 00 35");
  power_on();
  EXPECT_EQ(bus->servo(1).peek(mx::kLock), 0);
  EXPECT_EQ(bus->servo(1).peek(mx::kLed), 0);  // RAM back to power-on values
  EXPECT_EQ(ask("FF FF 01 04 03 05 05 ED"), "FF FF 01 02 00 FC");
  EXPECT_EQ(bus->servo(1).return_delay_register(), 5);
  ASSERT_EQ(ask("FF FF C8 04 03 18 00 18"), "FF FF C8 02 00 35");
  power_on();
  EXPECT_EQ(bus->servo(1).return_delay_register(), 5);
}

TEST_F(Mx28Test, PowerUpState) {
  ASSERT_EQ(ask("FF FF 01 05 03 1E 00 08 D0"), "FF FF 01 02 00 FC");
  plant.advance(1.0);
  bus->advance(0.001);
  ASSERT_EQ(bus->servo(1).peek_word(mx::kPresentPosition), 2048);
  ASSERT_EQ(ask("FF FF C8 04 03 18 00 18"), "FF FF C8 02 00 35");
  EXPECT_FALSE(plant.servo_power());
  power_on();
  EXPECT_EQ(bus->servo(1).peek(mx::kTorqueEnable), 0);
  EXPECT_FALSE(plant.command(0).torque_enabled);
  EXPECT_EQ(bus->servo(1).peek_word(mx::kGoalPosition), 2048);  // goal = present at power-up
}

TEST_F(Mx28Test, ResetRestoresFactoryDefaultsAndDropsOffTheBus) {
  EXPECT_EQ(ask("FF FF 01 02 06 F6"), "FF FF 01 02 00 FC");
  Mx28& s = bus->servo(1);
  EXPECT_EQ(s.id(), 1);
  EXPECT_EQ(s.baud_register(), 34);  // 57,600 bps: no longer hears the 1 Mbps bus
  EXPECT_EQ(s.return_delay_register(), 250);
  EXPECT_EQ(s.peek_word(mx::kCcwAngleLimit), 4095);
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "");
  // Another servo reset to factory takes ID 1 too, and is just as unreachable.
  std::string reset7 = "FF FF 07 02 06 F0";
  EXPECT_EQ(ask(reset7), "FF FF 07 02 00 F6");
  EXPECT_EQ(bus->servo(7).id(), 1);
}

TEST_F(Mx28Test, ResetKeepingIdAndBaudIsAnOption) {
  DarwinOptions o;
  o.mx28.reset_keeps_id_and_baud = true;
  make({}, o);
  power_on();
  ASSERT_EQ(ask(write_hex(3, mx::kTorqueEnable, {1})), "FF FF 03 02 00 FA");
  EXPECT_EQ(ask("FF FF 03 02 06 F4"), "FF FF 03 02 00 FA");
  Mx28& s = bus->servo(3);
  EXPECT_EQ(s.id(), 3);
  EXPECT_EQ(s.baud_register(), 1);
  EXPECT_EQ(s.return_delay_register(), 250);
  EXPECT_EQ(s.peek_word(mx::kCwAngleLimit), 0);
  EXPECT_EQ(s.peek(mx::kTorqueEnable), 0);
  EXPECT_EQ(ask("FF FF 03 02 01 F9"), "FF FF 03 02 00 FA");
}

TEST_F(Mx28Test, IdChangeAnswersWithNewId) {
  EXPECT_EQ(ask("FF FF 01 04 03 03 1E D6"), "FF FF 1E 02 00 DF");
  EXPECT_EQ(ask("FF FF 1E 02 01 DE"), "FF FF 1E 02 00 DF");
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "");
}

TEST_F(Mx28Test, ReturnLevelsAndBroadcast) {
  EXPECT_EQ(ask("FF FF 01 04 03 10 01 E6"), "");  // level 1 from now: WRITE silent
  EXPECT_EQ(ask("FF FF 01 04 02 24 02 D2"), "FF FF 01 04 00 DC 05 19");
  EXPECT_EQ(ask("FF FF 01 04 03 19 01 DD"), "");
  EXPECT_EQ(bus->servo(1).peek(mx::kLed), 1);
  EXPECT_EQ(ask("FF FF 01 04 03 10 00 E7"), "");  // level 0
  EXPECT_EQ(ask("FF FF 01 04 02 24 02 D2"), "");
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC");  // PING always
  EXPECT_EQ(ask("FF FF 01 02 7F 7D"), "");                    // error replies obey the level too
  // Broadcast READ: nobody answers; broadcast PING: only the CM730 (200 ms later).
  EXPECT_TRUE(send("FF FF FE 04 02 00 02 F9").empty());
  const auto r = send("FF FF FE 02 01 FE");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0], "FF FF C8 02 00 35");
}

TEST_F(Mx28Test, BroadcastPingAnswerIsAnOption) {
  DarwinOptions o;
  o.mx28.answer_broadcast_ping = true;
  make({}, o);
  power_on();
  const auto r = send("FF FF FE 02 01 FE");
  ASSERT_EQ(r.size(), 21u);
  EXPECT_EQ(r[0], "FF FF C8 02 00 35");
  EXPECT_EQ(r[1], "FF FF 01 02 00 FC");
  EXPECT_EQ(out.packets()[1].at, last_sent_at);  // servos answer at once, the CM730 200 ms later
  EXPECT_EQ(out.packets()[0].at - last_sent_at, 200ms);
}

TEST_F(Mx28Test, ChecksumPolicies) {
  // Default (e-manual reading): 0x10 for everything the level allows, a corrupt PING included.
  EXPECT_EQ(ask("FF FF 01 02 01 FA"), "FF FF 01 02 10 EC");
  EXPECT_EQ(ask("FF FF 01 04 02 24 02 D3"), "FF FF 01 02 10 EC");
  DarwinOptions o;
  o.mx28.checksum = ChecksumPolicy::LikeCm730;
  make({}, o);
  power_on();
  EXPECT_EQ(ask("FF FF 01 02 01 FA"), "");
  EXPECT_EQ(ask("FF FF 01 04 02 24 02 D3"), "FF FF 01 02 10 EC");
  o.mx28.checksum = ChecksumPolicy::Silent;
  make({}, o);
  power_on();
  EXPECT_EQ(ask("FF FF 01 02 01 FA"), "");
  EXPECT_EQ(ask("FF FF 01 04 02 24 02 D3"), "");
}

TEST_F(Mx28Test, ServoMovesTowardGoalAtNoLoadSpeed) {
  ASSERT_EQ(ask("FF FF 01 05 03 1E 00 08 D0"), "FF FF 01 02 00 FC");  // 1500 -> 2048
  bus->advance(0.05);
  Mx28& s = bus->servo(1);
  const double moved = 55.0 * 2 * M_PI / 60.0 * 0.05;  // rad
  EXPECT_NEAR(s.peek_word(mx::kPresentPosition), 1500 + moved / protocols::kRadPerServoCount, 1.0);
  EXPECT_EQ(s.peek(mx::kMoving), 1);
  EXPECT_EQ(s.peek_word(mx::kPresentSpeed), protocols::rad_per_s_to_present_speed(55.0 * 2 * M_PI / 60.0));
  bus->advance(1.0);
  EXPECT_EQ(s.peek_word(mx::kPresentPosition), 2048);
  EXPECT_EQ(s.peek(mx::kMoving), 0);
  EXPECT_EQ(s.peek_word(mx::kPresentSpeed), 0);
  // Moving backwards: CW direction bit in PRESENT_SPEED.
  ASSERT_EQ(ask(word_hex(1, mx::kGoalPosition, 1000)), "FF FF 01 02 00 FC");
  bus->advance(0.01);
  EXPECT_TRUE(s.peek_word(mx::kPresentSpeed) & protocols::kDirectionBit);
}

TEST_F(Mx28Test, MovingSpeedLimitsTheIdealServo) {
  ASSERT_EQ(ask(word_hex(1, mx::kMovingSpeed, 100)), "FF FF 01 02 00 FC");  // 11.4 rpm
  ASSERT_EQ(ask("FF FF 01 05 03 1E 00 08 D0"), "FF FF 01 02 00 FC");
  bus->advance(0.1);
  const double moved = protocols::moving_speed_to_rad_per_s(100) * 0.1;
  EXPECT_NEAR(bus->servo(1).peek_word(mx::kPresentPosition), 1500 + moved / protocols::kRadPerServoCount, 1.0);
}

TEST_F(Mx28Test, LimpWithTorqueOff) {
  ASSERT_EQ(ask("FF FF 01 05 03 1E 00 08 D0"), "FF FF 01 02 00 FC");
  ASSERT_EQ(ask(write_hex(1, mx::kTorqueEnable, {0})), "FF FF 01 02 00 FC");
  bus->advance(0.5);
  EXPECT_EQ(bus->servo(1).peek_word(mx::kPresentPosition), 1500);
  EXPECT_EQ(bus->servo(1).peek(mx::kMoving), 0);
}

TEST_F(Mx28Test, OverloadInShutdownMaskCutsTorqueUntilRewritten) {
  FaultPlan f;
  f.servo_errors.push_back({0.05, 1, protocols::error_bit::kOverload, std::nullopt});
  make({}, {}, f);
  power_on();
  ASSERT_EQ(ask("FF FF 01 05 03 1E 00 08 D0"), "FF FF 01 02 00 FC");
  bus->advance(0.04);
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC");
  bus->advance(0.01);
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 20 DC");  // overload in every status
  EXPECT_EQ(bus->servo(1).peek_word(mx::kTorqueLimit), 0);
  EXPECT_DOUBLE_EQ(plant.command(0).torque_limit_fraction, 0.0);
  EXPECT_TRUE(bus->servo(1).alarm_led());
  const auto pos = bus->servo(1).peek_word(mx::kPresentPosition);
  ASSERT_LT(pos, 2000);
  bus->advance(0.01);
  EXPECT_EQ(bus->servo(1).peek_word(mx::kPresentPosition), pos);  // no torque: no motion
  EXPECT_EQ(ask("FF FF 01 05 03 22 FF 03 D2"), "FF FF 01 02 20 DC");  // rewritten
  EXPECT_EQ(bus->servo(1).peek_word(mx::kTorqueLimit), 1023);
  bus->advance(0.01);
  EXPECT_GT(bus->servo(1).peek_word(mx::kPresentPosition), pos);
}

TEST_F(Mx28Test, VoltageErrorNotInShutdownMaskKeepsTorque) {
  FaultPlan f;
  f.servo_errors.push_back({0.0, 2, protocols::error_bit::kInputVoltage, 0.2});
  make({}, {}, f);
  power_on();
  EXPECT_EQ(ask("FF FF 02 02 01 FA"), "FF FF 02 02 01 FA");
  EXPECT_EQ(bus->servo(2).peek_word(mx::kTorqueLimit), 1023);
  bus->advance(0.3);
  EXPECT_EQ(ask("FF FF 02 02 01 FA"), "FF FF 02 02 00 FB");  // duration over
}

TEST_F(Mx28Test, OverheatFromPlantTemperature) {
  plant.set_temperature(4, 81.0);  // servo 5, limit 80
  bus->advance(0.01);
  EXPECT_EQ(bus->servo(5).peek(mx::kPresentTemperature), 81);
  EXPECT_EQ(bus->servo(5).active_conditions(), protocols::error_bit::kOverheating);
  EXPECT_EQ(bus->servo(5).peek_word(mx::kTorqueLimit), 0);
  plant.set_supply_voltage(15.0);  // above the DARwIn high limit 14.0 V
  bus->advance(0.01);
  EXPECT_EQ(bus->servo(6).active_conditions(), protocols::error_bit::kInputVoltage);
  EXPECT_EQ(bus->servo(6).peek(mx::kPresentVoltage), 150);
}

TEST_F(Mx28Test, BroadcastPowerOnIsNotSeenByTheServosItPowers) {
  ASSERT_EQ(ask("FF FF C8 04 03 18 00 18"), "FF FF C8 02 00 35");
  EXPECT_TRUE(send("FF FF FE 04 03 18 01 E1").empty());  // CM730: power on; servos were off
  EXPECT_TRUE(bus->cm730().dxl_power());
  EXPECT_EQ(bus->servo(1).peek(mx::kTorqueEnable), 0);
  EXPECT_TRUE(send("FF FF FE 04 03 18 01 E1").empty());  // now they hear it: TORQUE_ENABLE = 1
  EXPECT_EQ(bus->servo(1).peek(mx::kTorqueEnable), 1);
}

}  // namespace
}  // namespace darwin::sim::test

namespace darwin::sim::test {
namespace {

TEST_F(BusTest, StartStateStandingForScenarios) {
  DarwinOptions o;
  o.start.dxl_power = true;
  o.start.torque_on = true;
  std::array<std::uint16_t, kServoCount> goal;
  goal.fill(2048);
  goal[2] = 100;  // servo 3: below its CW limit 1195 -> clamped
  o.start.goal = goal;
  make({}, o);
  EXPECT_TRUE(bus->cm730().dxl_power());
  EXPECT_TRUE(plant.servo_power());
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC");
  EXPECT_EQ(bus->servo(1).peek(protocols::mx28::kTorqueEnable), 1);
  EXPECT_EQ(bus->servo(1).peek_word(protocols::mx28::kGoalPosition), 2048);
  EXPECT_EQ(bus->servo(3).peek_word(protocols::mx28::kGoalPosition), 1195);
  EXPECT_TRUE(plant.command(0).torque_enabled);
  EXPECT_DOUBLE_EQ(plant.command(0).goal_position_rad, 0.0);
}

// The write validation's address -> register index answers what ControlTable::at answers, for every
// address of every device table.
struct RegisterProbe : Device {
  using Device::Device;
  using Device::register_at;
  bool handle(const InstructionPacket&, StatusReply&) override { return false; }
  bool handle_corrupt(const InstructionPacket&, StatusReply&) override { return false; }
  bool bulk_read(std::uint8_t, std::uint8_t, StatusReply&) override { return false; }
};

TEST(DeviceRegisterIndex, SameAsTheControlTableLookup) {
  for (const protocols::ControlTable* t : {&protocols::mx28_table(), &protocols::cm730_table(), &protocols::fsr_table()}) {
    const RegisterProbe d(*t);
    for (int a = 0; a < 256; ++a)
      EXPECT_EQ(d.register_at(static_cast<std::uint8_t>(a)), t->at(static_cast<std::uint8_t>(a))) << t->device << " " << a;
  }
}

}  // namespace
}  // namespace darwin::sim::test
