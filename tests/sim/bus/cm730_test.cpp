// CM730 firmware 0x13 behaviour, golden bytes (docs/dynamixel-cm730-mx28.md §1.3 worked packets, §1.4, §1.6, §3).
#include "bus_test_util.hpp"

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/units.hpp"

namespace darwin::sim::test {
namespace {

namespace cm = protocols::cm730;

TEST_F(BusTest, Cm730PingWorkedPacket) { EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35"); }

TEST_F(BusTest, Cm730ReadModelAndVersion) {
  EXPECT_EQ(ask("FF FF C8 04 02 00 03 2E"), "FF FF C8 05 00 00 73 13 AC");
}

TEST_F(BusTest, Cm730DefaultsFromRomImage) {
  Cm730& c = bus->cm730();
  EXPECT_EQ(c.id(), 200);
  EXPECT_EQ(c.baud_register(), 1);
  EXPECT_EQ(c.return_delay_register(), 0);
  EXPECT_EQ(c.return_level(), 2);
  EXPECT_FALSE(c.dxl_power());
  EXPECT_EQ(c.head_led(), 0x03E0);  // boot green
  EXPECT_EQ(c.eye_led(), 0x7C00);   // boot blue
  EXPECT_EQ(c.peek(cm::kVoltage), 120);
  EXPECT_EQ(c.peek_word(cm::kLeftMic), 512);
  EXPECT_EQ(c.peek_word(cm::kRightMic), 512);
}

TEST_F(BusTest, Cm730PowerOnWorkedPacketGatesServos) {
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "");  // rail off: servos silent
  EXPECT_FALSE(plant.servo_power());
  power_on();
  EXPECT_TRUE(plant.servo_power());
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "FF FF 01 02 00 FC");
  // Power off again: silent.
  EXPECT_EQ(ask("FF FF C8 04 03 18 00 18"), "FF FF C8 02 00 35");
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "");
}

TEST_F(BusTest, Cm730HeadLedWorkedPackets) {
  EXPECT_EQ(ask("FF FF C8 05 03 1A 1F 02 F4"), "FF FF C8 02 00 35");
  EXPECT_EQ(bus->cm730().head_led(), 0x021F);
  EXPECT_EQ(ask("FF FF C8 05 03 1A E0 03 32"), "FF FF C8 02 00 35");
  EXPECT_EQ(bus->cm730().head_led(), 0x03E0);
}

TEST_F(BusTest, Cm730BulkReadWorkedPacket) {
  power_on();
  EXPECT_EQ(ask("FF FF FE 06 92 00 1E C8 18 6B"),
            "FF FF C8 20 00 01 00 E0 03 00 7C 00 00 00 00 00 00 00 00 00 02 00 02 00 02 00 02 00 02 80 02 78 00 02 00 B1");
}

TEST_F(BusTest, Cm730WriteRejectedWholeWithRangeError) {
  const std::string range = "FF FF C8 02 08 2D";
  EXPECT_EQ(ask("FF FF C8 04 03 1E 01 11"), range);     // BUTTON (30) is read-only
  EXPECT_EQ(ask("FF FF C8 04 03 1B 02 13"), range);     // starts on the high byte of LED_HEAD
  EXPECT_EQ(ask("FF FF C8 05 03 19 01 1F F6"), range);  // ends on the low byte of LED_HEAD
  EXPECT_EQ(ask("FF FF C8 04 03 18 02 16"), range);     // DXL_POWER 2 out of 0..1
  EXPECT_EQ(ask("FF FF C8 05 03 59 00 00 D6"), range);  // 89..90: past the table
  // Nothing of a rejected write lands: LED_PANNEL stayed 0, power stayed off.
  EXPECT_EQ(bus->cm730().panel_leds(), 0);
  EXPECT_EQ(bus->cm730().head_led(), 0x03E0);
  EXPECT_FALSE(bus->cm730().dxl_power());
}

TEST_F(BusTest, Cm730WriteRangeRules) {
  protocols::Bytes req;
  auto write = [&](std::uint8_t addr, std::vector<std::uint8_t> data) {
    req.clear();
    protocols::encode_write(req, cm::kId, addr, data);
    return ask(protocols::to_hex(req));
  };
  const std::string ok = "FF FF C8 02 00 35", range = "FF FF C8 02 08 2D";
  EXPECT_EQ(write(cm::kLedPanel, {7}), ok);
  EXPECT_EQ(write(cm::kLedPanel, {8}), range);
  EXPECT_EQ(write(cm::kLedHead, {0xFF, 0x7F}), ok);
  EXPECT_EQ(write(cm::kLedHead, {0xFF, 0x80}), range);  // high byte 0..127
  EXPECT_EQ(write(cm::kLedPanel, {1, 0x1F, 0x02, 0x00, 0x7C}), ok);  // 25..29 in one go
  EXPECT_EQ(bus->cm730().eye_led(), 0x7C00);
  EXPECT_EQ(write(cm::kLedEye, {0, 0, 0}), range);                    // 28..30 touches BUTTON
  EXPECT_EQ(write(protocols::common::kReturnLevel, {3}), range);
  EXPECT_EQ(write(19, {0}), range);                                    // reserved
  EXPECT_EQ(write(cm::kGyroZ, {0, 2}), range);
  EXPECT_EQ(write(protocols::common::kBaudRate, {0}), range);          // 1..254
  EXPECT_EQ(write(protocols::common::kId, {254}), range);
}

TEST_F(BusTest, Cm730RegWriteActionAndUnknownAreInstructionErrors) {
  const std::string instr = "FF FF C8 02 40 F5";
  EXPECT_EQ(ask("FF FF C8 04 04 19 01 15"), instr);  // REG_WRITE not implemented by fw 0x13
  EXPECT_EQ(bus->cm730().panel_leds(), 0);
  EXPECT_EQ(ask("FF FF C8 02 05 30"), instr);        // ACTION
  EXPECT_EQ(ask("FF FF C8 02 7F B6"), instr);        // undefined
  EXPECT_EQ(ask("FF FF FE 02 05 FA"), "");           // broadcast ACTION: no reply
}

TEST_F(BusTest, Cm730ChecksumErrors) {
  EXPECT_EQ(ask("FF FF C8 02 01 33"), "");                   // corrupt PING: nothing at all
  EXPECT_EQ(ask("FF FF C8 04 02 00 03 2F"), "FF FF C8 02 10 25");  // corrupt READ: 0x10
  EXPECT_EQ(ask("FF FF C8 04 03 18 01 18"), "FF FF C8 02 10 25");  // corrupt WRITE: 0x10, nothing done
  EXPECT_FALSE(bus->cm730().dxl_power());
  EXPECT_EQ(ask("FF FF FE 04 03 18 01 E0"), "");             // corrupt broadcast: no reply
  // The receiver resumes right after a corrupt packet.
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");
}

TEST_F(BusTest, Cm730ReadHasNoRangeCheck) {
  // 80 is ADC15 high byte (512 -> 02); 81..89 hold nothing the firmware fills; 90.. past the table.
  EXPECT_EQ(ask("FF FF C8 04 02 50 14 CD"),
            "FF FF C8 16 00 02 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 1F");
  // A READ reaching past the 256-byte RAM is capped at 253 bytes (LENGTH must fit a byte).
  const auto r = send("FF FF C8 04 02 F0 FF 42");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(H(r[0]).size(), 6u + 253u);
}

TEST_F(BusTest, Cm730ResetRepliesThenRebootsWithPowerOff) {
  power_on();
  ASSERT_EQ(ask("FF FF C8 05 03 1A 1F 02 F4"), "FF FF C8 02 00 35");
  EXPECT_EQ(ask("FF FF C8 02 06 2F"), "FF FF C8 02 00 35");
  EXPECT_FALSE(bus->cm730().dxl_power());
  EXPECT_EQ(bus->cm730().head_led(), 0x03E0);
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "");
  power_on();
  EXPECT_EQ(ask("FF FF C8 02 07 2E"), "FF FF C8 02 00 35");  // DIGITAL_RESET likewise
  EXPECT_FALSE(bus->cm730().dxl_power());
}

TEST_F(BusTest, Cm730BroadcastPingAnsweredAfterIdMilliseconds) {
  const auto r = send("FF FF FE 02 01 FE");
  ASSERT_EQ(out.packets().size(), 1u);
  EXPECT_EQ(r[0], "FF FF C8 02 00 35");
  EXPECT_EQ(out.packets()[0].at - last_sent_at, 200ms);
}

TEST_F(BusTest, Cm730SyncWriteSliceApplied) {
  EXPECT_TRUE(send("FF FF FE 06 83 18 01 C8 01 96").empty());
  EXPECT_TRUE(bus->cm730().dxl_power());
}

TEST_F(BusTest, Cm730ReturnLevels) {
  protocols::Bytes req;
  protocols::encode_write(req, cm::kId, protocols::common::kReturnLevel, std::vector<std::uint8_t>{1});
  EXPECT_EQ(ask(protocols::to_hex(req)), "");  // the reply rule uses the new level
  EXPECT_EQ(ask("FF FF C8 04 02 00 03 2E"), "FF FF C8 05 00 00 73 13 AC");
  EXPECT_EQ(ask("FF FF C8 04 03 18 01 17"), "");
  EXPECT_TRUE(bus->cm730().dxl_power());
  EXPECT_EQ(ask("FF FF C8 04 03 18 01 18"), "");  // corrupt WRITE at level 1: silent
  EXPECT_EQ(ask("FF FF C8 04 02 00 03 2F"), "FF FF C8 02 10 25");  // corrupt READ: still answered
  req.clear();
  protocols::encode_write(req, cm::kId, protocols::common::kReturnLevel, std::vector<std::uint8_t>{0});
  EXPECT_EQ(ask(protocols::to_hex(req)), "");
  EXPECT_EQ(ask("FF FF C8 04 02 00 03 2E"), "");  // level 0: READ silent
  EXPECT_EQ(ask("FF FF C8 02 01 34"), "FF FF C8 02 00 35");  // PING always
  EXPECT_EQ(ask("FF FF FE 06 92 00 1E C8 18 6B"), "");       // bulk entry answered like a READ
}

TEST_F(BusTest, Cm730BroadcastReadAndWriteNeverAnswered) {
  EXPECT_EQ(ask("FF FF FE 04 02 00 02 F9"), "");
  EXPECT_EQ(ask("FF FF FE 04 03 18 01 E1"), "");
  EXPECT_TRUE(bus->cm730().dxl_power());
}

TEST_F(BusTest, Cm730BaudRegisterChangesHostRateAndServoReachability) {
  power_on();
  EXPECT_EQ(bus->host_bps(), 1'000'000u);
  EXPECT_EQ(ask("FF FF C8 04 03 04 03 29"), "FF FF C8 02 00 35");
  EXPECT_EQ(bus->host_bps(), 500'000u);
  EXPECT_EQ(ask("FF FF 01 02 01 FB"), "");  // servos still at 1 Mbps
}

class FakePlant final : public Plant {
 public:
  void set_servo_power(bool) override {}
  void set_servo_command(int, const ServoCommand&) override {}
  void advance(double dt) override { t += dt; }
  double time_s() const override { return t; }
  ServoState servo_state(int) const override { return {}; }
  ImuState imu() const override { return imu_state; }
  FootSensors foot(Foot f) const override { return feet[static_cast<int>(f)]; }
  double supply_voltage_v() const override { return volts; }
  std::uint8_t buttons() const override { return button_bits; }
  double t = 0;
  ImuState imu_state;
  FootSensors feet[2];
  double volts = 12.0;
  std::uint8_t button_bits = 0;
};

TEST(Cm730Sensors, ImuButtonVoltageFromPlant) {
  FakePlant plant;
  plant.imu_state.specific_force_mps2 = {1.0, -2.0, 9.0};
  plant.imu_state.angular_rate_rad_s = {0.5, -0.25, 1.0};
  plant.volts = 11.64;
  plant.button_bits = 0x2;
  Cm730Options opt;
  opt.imu.gyro.dps_per_count = protocols::GyroScale::kWebotsBold;
  opt.imu.accel_z_sign = -1;
  Cm730 c(plant, nullptr, opt);
  c.update_from_plant();
  const auto expect = protocols::body_to_cm730_counts({1.0, -2.0, 9.0}, {0.5, -0.25, 1.0}, opt.imu);
  EXPECT_EQ(c.peek_word(cm::kGyroX), expect.gyro_x);
  EXPECT_EQ(c.peek_word(cm::kGyroY), expect.gyro_y);
  EXPECT_EQ(c.peek_word(cm::kGyroZ), expect.gyro_z);
  EXPECT_EQ(c.peek_word(cm::kAccelX), expect.accel_x);
  EXPECT_EQ(c.peek_word(cm::kAccelY), expect.accel_y);
  EXPECT_EQ(c.peek_word(cm::kAccelZ), expect.accel_z);
  EXPECT_LT(c.peek_word(cm::kAccelZ), 512);  // accel-Z sign -1: reads below mid-scale upright
  EXPECT_LT(c.peek_word(cm::kGyroX), 512);   // +x roll rate reads below 512 (GYRO_X about backward)
  EXPECT_EQ(c.peek(cm::kButton), 0x2);
  EXPECT_EQ(c.peek(cm::kVoltage), 116);
}

TEST(Cm730Sensors, ZeroOffsetsShiftEveryChannelByTheirCounts) {
  FakePlant plant;
  plant.imu_state.specific_force_mps2 = {1.0, -2.0, 9.0};
  plant.imu_state.angular_rate_rad_s = {0.5, -0.25, 1.0};
  Cm730Options opt;
  opt.imu.gyro.dps_per_count = protocols::GyroScale::kOlderFirmware500dps;
  opt.imu.accel_z_sign = -1;
  const auto nominal = protocols::body_to_cm730_counts({1.0, -2.0, 9.0}, {0.5, -0.25, 1.0}, opt.imu);
  opt.gyro_zero = {500, 520, 530};
  opt.accel_zero = {517, 509, 514};
  Cm730 c(plant, nullptr, opt);
  c.update_from_plant();
  EXPECT_EQ(c.peek_word(cm::kGyroX), nominal.gyro_x - 12);
  EXPECT_EQ(c.peek_word(cm::kGyroY), nominal.gyro_y + 8);
  EXPECT_EQ(c.peek_word(cm::kGyroZ), nominal.gyro_z + 18);
  EXPECT_EQ(c.peek_word(cm::kAccelX), nominal.accel_x + 5);
  EXPECT_EQ(c.peek_word(cm::kAccelY), nominal.accel_y - 3);
  EXPECT_EQ(c.peek_word(cm::kAccelZ), nominal.accel_z + 2);  // the zero in counts, whatever the Z sign
  // At rest a fraction of a count is a bias below one count: 512.4 reads 512, 512.6 reads 513.
  plant.imu_state.angular_rate_rad_s = {0, 0, 0};
  opt.gyro_zero = {512.4, 512.6, 511.4};
  Cm730 f(plant, nullptr, opt);
  f.update_from_plant();
  EXPECT_EQ(f.peek_word(cm::kGyroX), 512);
  EXPECT_EQ(f.peek_word(cm::kGyroY), 513);
  EXPECT_EQ(f.peek_word(cm::kGyroZ), 511);
}

TEST(Cm730Sensors, AdcNoiseIsBoundedAndSeeded) {
  FakePlant plant;
  Cm730Options opt;
  opt.adc_noise = 4;
  opt.noise_seed = 99;
  Cm730 a(plant, nullptr, opt), b(plant, nullptr, opt);
  StatusReply ra, rb;
  bool varied = false;
  for (int i = 0; i < 50; ++i) {
    ra.clear();
    rb.clear();
    ASSERT_TRUE(a.bulk_read(cm::kLeftMic, 30, ra));
    ASSERT_TRUE(b.bulk_read(cm::kLeftMic, 30, rb));
    EXPECT_EQ(ra.data, rb.data);  // same seed, same draws
    for (int k = 0; k < 15; ++k) {
      const int v = ra.data[2 * k] | (ra.data[2 * k + 1] << 8);
      EXPECT_GE(v, 508);
      EXPECT_LE(v, 516);
      varied = varied || v != 512;
    }
  }
  EXPECT_TRUE(varied);
}

}  // namespace
}  // namespace darwin::sim::test
