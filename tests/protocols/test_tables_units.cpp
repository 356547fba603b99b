#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <set>

#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/units.hpp"

using namespace darwin::protocols;

TEST(ControlTables, RegistersAreOrderedNonOverlappingAndInsideTheTable) {
  for (const ControlTable* t : {&cm730_table(), &mx28_table(), &fsr_table()}) {
    int next_free = 0;
    std::set<std::string_view> names;
    for (const auto& r : t->registers) {
      EXPECT_GE(r.address, next_free) << t->device << " " << r.name;
      EXPECT_TRUE(r.size == 1 || r.size == 2) << r.name;
      EXPECT_LE(r.address + r.size, t->length) << r.name;
      EXPECT_TRUE(names.insert(r.name).second) << "duplicate " << r.name;
      if (r.access == Access::ReadWrite && r.has_default) {
        EXPECT_GE(r.default_value, r.min) << r.name;
        EXPECT_LE(r.default_value, r.max) << r.name;
      }
      next_free = r.address + r.size;
    }
  }
}

TEST(ControlTables, KnownFactsFromTheReference) {
  const auto& mx = mx28_table();
  EXPECT_EQ(mx.find("goal_position")->address, mx28::kGoalPosition);
  EXPECT_EQ(mx.at(31)->name, "GOAL_POSITION");  // high byte belongs to the same item
  EXPECT_EQ(mx.find("P_GAIN")->default_value, 32);
  EXPECT_EQ(mx.find("RETURN_DELAY_TIME")->default_value, 250);
  EXPECT_EQ(mx.find("ALARM_SHUTDOWN")->default_value, 0x24);
  EXPECT_EQ(mx.find("CCW_ANGLE_LIMIT")->default_value, 4095);
  EXPECT_EQ(mx.find("PRESENT_POSITION")->access, Access::ReadOnly);
  EXPECT_EQ(mx.find("ID")->area, Area::Eeprom);
  EXPECT_EQ(mx.find("TORQUE_ENABLE")->area, Area::Ram);
  EXPECT_EQ(mx.find("TORQUE_ENABLE")->address, mx28::kEepromEnd);

  const auto& cm = cm730_table();
  EXPECT_EQ(cm.find("DXL_POWER")->address, cm730::kDxlPower);
  EXPECT_EQ(cm.find("ACCEL_Z")->address, cm730::kAccelZ);
  EXPECT_EQ(cm.find("GYRO_X")->address, cm730::kGyroX);
  EXPECT_EQ(cm.find("RIGHT_MIC")->address, cm730::kRightMic);
  EXPECT_EQ(cm.find("BAUD_RATE")->min, 1);
  EXPECT_EQ(cm.at(31), nullptr);  // unused byte
  EXPECT_EQ(cm.find("no_such_register"), nullptr);

  EXPECT_EQ(fsr_table().find("FSR_X")->address, fsr::kFsrX);
  EXPECT_EQ(model_name(29), "MX-28");
  EXPECT_EQ(model_name(0x7300), "CM-730");
  EXPECT_EQ(model_name(0x0154), "FSR");
  EXPECT_EQ(model_name(1234), "unknown");
  EXPECT_EQ(cm730::make_color(255, 128, 0), 0x021F);  // the framework's orange
}

TEST(Units, ServoAngles) {
  EXPECT_DOUBLE_EQ(servo_counts_to_radians(2048), 0.0);
  EXPECT_NEAR(servo_counts_to_radians(3072), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(servo_counts_to_radians(1024), -std::numbers::pi / 2, 1e-12);
  for (int c = 0; c <= 4095; ++c) ASSERT_EQ(radians_to_servo_counts(servo_counts_to_radians(c)), c);
  EXPECT_EQ(radians_to_servo_counts(10.0), 4095);
  EXPECT_EQ(radians_to_servo_counts(-10.0), 0);
  // ROBOTIS' conversions, e.g. the joint-limit table of dynamixel-cm730-mx28.md §5.4: -75 deg -> 1195, 135 deg -> 3584.
  EXPECT_EQ(degrees_to_servo_counts_robotis(-75), 1195);
  EXPECT_EQ(degrees_to_servo_counts_robotis(135), 3584);
  EXPECT_EQ(degrees_to_servo_counts_robotis(-6), 1980);
  EXPECT_NEAR(servo_counts_to_degrees_robotis(2048 + 100), 8.8, 1e-12);
}

TEST(Units, SpeedAndLoadDirectionBit) {
  EXPECT_NEAR(present_speed_to_rad_per_s(100), 100 * 0.114 * 2 * std::numbers::pi / 60, 1e-12);
  EXPECT_NEAR(present_speed_to_rad_per_s(0x400 | 100), -100 * 0.114 * 2 * std::numbers::pi / 60, 1e-12);
  EXPECT_EQ(rad_per_s_to_present_speed(-1.0) & kDirectionBit, kDirectionBit);
  EXPECT_EQ(rad_per_s_to_present_speed(1.0) & kDirectionBit, 0);
  EXPECT_EQ(rad_per_s_to_present_speed(0.0), 0);
  EXPECT_NEAR(present_speed_to_rad_per_s(rad_per_s_to_present_speed(-3.3)), -3.3, kRadPerSecPerSpeedUnit / 2);
  EXPECT_NEAR(present_load_to_fraction(0x400 | 500), -0.5, 1e-12);
  EXPECT_EQ(fraction_to_present_load(0.25), 250);
  EXPECT_EQ(fraction_to_present_load(-0.25), 0x400 | 250);
  EXPECT_EQ(fraction_to_present_load(-5.0), 0x400 | 1023);
  EXPECT_EQ(rad_per_s_to_moving_speed(0.0), 1) << "0 would mean 'no limit', the opposite of slowest";
}

TEST(Units, Cm730ImuCountsAndAxes) {
  EXPECT_EQ(mps2_to_accel_counts(0), 512);
  EXPECT_EQ(mps2_to_accel_counts(kStandardGravity), 640);
  EXPECT_EQ(mps2_to_accel_counts(-kStandardGravity), 384);
  EXPECT_EQ(mps2_to_accel_counts(100), 1023);  // saturates at ±4 g
  EXPECT_EQ(mps2_to_accel_counts(-100), 0);
  EXPECT_NEAR(accel_counts_to_mps2(640), kStandardGravity, 1e-12);
  EXPECT_EQ(rad_per_s_to_gyro_counts(0), 512);
  EXPECT_NEAR(gyro_counts_to_rad_per_s(513, GyroScale{3.125}), 3.125 * std::numbers::pi / 180, 1e-12);

  // Upright and still: gravity's reaction reads +z; robot pitched forward reads +x (ACCEL_Y rises).
  const auto upright = body_to_cm730_counts({0, 0, kStandardGravity}, {});
  EXPECT_EQ(upright.accel_x, 512);
  EXPECT_EQ(upright.accel_y, 512);
  EXPECT_EQ(upright.accel_z, 640);
  const auto force_to_the_left = body_to_cm730_counts({0, 2.0, 9.6}, {});
  EXPECT_LT(force_to_the_left.accel_x, 512) << "ACCEL_X is positive towards the robot's right";
  const auto rolling = body_to_cm730_counts({}, {0.5, 0.0, 0.0});
  EXPECT_LT(rolling.gyro_x, 512) << "GYRO_X is about the backward axis";

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> a(-30, 30), w(-3, 3);
  for (int i = 0; i < 1000; ++i) {
    const BodyVector f{a(rng), a(rng), a(rng)}, r{w(rng), w(rng), w(rng)};
    BodyVector f2, r2;
    cm730_counts_to_body(body_to_cm730_counts(f, r), f2, r2);
    EXPECT_NEAR(f2.x, f.x, 0.04);
    EXPECT_NEAR(f2.y, f.y, 0.04);
    EXPECT_NEAR(f2.z, f.z, 0.04);
    EXPECT_NEAR(r2.x, r.x, 0.004);
    EXPECT_NEAR(r2.y, r.y, 0.004);
    EXPECT_NEAR(r2.z, r.z, 0.004);
  }
}

TEST(Units, BaudAndVoltage) {
  EXPECT_EQ(baud_register_to_bps(1), 1'000'000u);
  EXPECT_EQ(baud_register_to_bps(34), 57'142u);
  EXPECT_EQ(baud_register_to_bps(252), 3'000'000u);
  EXPECT_EQ(volts_to_tenths(12.04), 120);
  EXPECT_DOUBLE_EQ(tenths_to_volts(121), 12.1);
}
TEST(Units, ImuZerosAndScalesOfAUnitAreUsedBothWays) {
  ImuConvention unit;
  unit.gyro_zero = {511.6, 512.3, 512.4};
  unit.accel_zero = {517, 509, 514};
  unit.accel_counts_per_g = {126, 130, 127};
  // At rest and upright this unit reads its zeros and zero + 1 g on Z.
  BodyVector f, w;
  Cm730ImuCounts rest;
  rest.accel_x = 517, rest.accel_y = 509, rest.accel_z = 514 + 127;
  rest.gyro_x = 512, rest.gyro_y = 512, rest.gyro_z = 512;
  cm730_counts_to_body(rest, f, w, unit);
  EXPECT_NEAR(f.x, 0, 1e-12);
  EXPECT_NEAR(f.y, 0, 1e-12);
  EXPECT_NEAR(f.z, kStandardGravity, 1e-12);
  EXPECT_NEAR(w.z, -0.4 * 0.448 * std::numbers::pi / 180, 1e-12);  // 512 - 512.4 counts
  // With the nominal convention the same bytes read as a tilt: what calibration removes.
  cm730_counts_to_body(rest, f, w, ImuConvention{});
  EXPECT_GT(std::abs(f.x) + std::abs(f.y), 0.5);
  // Encoding with the unit's convention inverts its decoding (to the count).
  const auto c = body_to_cm730_counts({1.0, -2.0, 9.0}, {0.3, -0.2, 0.1}, unit);
  cm730_counts_to_body(c, f, w, unit);
  EXPECT_NEAR(f.x, 1.0, kStandardGravity / 126);
  EXPECT_NEAR(f.y, -2.0, kStandardGravity / 126);
  EXPECT_NEAR(w.x, 0.3, 0.448 * std::numbers::pi / 180);
}

