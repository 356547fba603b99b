// FaultPolicy (controller/app/fault_policy.hpp) period by period: what stops the walk, what ends the
// run at once, what is only counted.
#include <gtest/gtest.h>

#include "fault_policy.hpp"

namespace {

using namespace darwin::controller;
using namespace darwin::controller::app;

io::RobotState answered() {
  io::RobotState s;
  s.devices_answered = s.devices_expected = 21;
  s.cm730_valid = s.imu_valid = true;
  s.joint_valid.fill(true);
  return s;
}

const io::HwResult kOk{};
const io::HwResult kBusError{io::HwStatus::BusError, "BULK_READ: ID 8: no reply"};

TEST(FaultPolicy, LostRepliesOfSomeDevicesAreCountedNotActedOn) {
  FaultPolicy p(FaultParams{});
  for (int k = 0; k < 1000; ++k) {
    io::RobotState s = answered();
    s.devices_answered = 8;  // the chain broke at ID 8: the servos after it stayed silent
    for (int i = 7; i < io::kJoints; ++i) s.joint_valid[i] = false;
    const auto& v = p.update(kBusError, s);
    ASSERT_FALSE(v.stop_walking) << k;
  }
  EXPECT_EQ(p.counts().stale_periods, 1000);
  EXPECT_EQ(p.counts().failed_periods, 0);
  EXPECT_EQ(p.counts().servo_stale[19], 1000);
  EXPECT_EQ(p.counts().servo_stale[0], 0);
}

TEST(FaultPolicy, PeriodsWithoutAnyReplyStopTheWalkAfterTheConfiguredRun) {
  FaultParams params;
  params.bus_failures = 4;
  FaultPolicy p(params);
  io::RobotState none = answered();
  none.devices_answered = 0, none.cm730_valid = none.imu_valid = false;
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(p.update(kBusError, none).stop_walking);
  io::RobotState good = answered();
  p.update(kOk, good);  // one good period resets the run
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(p.update(kBusError, none).stop_walking);
  const auto& v = p.update(kBusError, none);
  EXPECT_TRUE(v.stop_walking);
  EXPECT_FALSE(v.stop_now);
  EXPECT_EQ(v.kind, FaultKind::BusFailing);
  EXPECT_EQ(v.exit_code, 6);
  EXPECT_EQ(v.reason, "bus failing: 4 periods in a row without any reply (BULK_READ: ID 8: no reply)");
  EXPECT_EQ(p.counts().longest_failure_run, 4);
  // Without the CM730 (the IMU) it counts too, even if servos answer.
  FaultPolicy q(params);
  io::RobotState no_cm730 = answered();
  no_cm730.cm730_valid = no_cm730.imu_valid = false, no_cm730.devices_answered = 20;
  for (int k = 0; k < 4; ++k) q.update(kBusError, no_cm730);
  EXPECT_TRUE(q.verdict().stop_walking);
  EXPECT_NE(q.verdict().reason.find("without the CM730"), std::string::npos);
}

TEST(FaultPolicy, ServoAlarmRecoversTheServoOnceAndScalesItsGain) {
  FaultPolicy p(FaultParams{});
  io::RobotState s = answered();
  s.servo_error[12] = 0x20;
  auto v = p.update(kOk, s);
  EXPECT_FALSE(v.stop_walking) << "one reply with the bit may be a bit error";
  s = answered(), s.servo_error[12] = 0x20;
  v = p.update(kOk, s);
  EXPECT_FALSE(v.stop_walking);
  s = answered(), s.servo_error[12] = 0x20;
  v = p.update(kOk, s);
  EXPECT_TRUE(v.stop_walking) << "the third reply in a row confirms it";
  EXPECT_EQ(v.exit_code, 4);
  EXPECT_EQ(v.recover_servo, 12);
  EXPECT_DOUBLE_EQ(p.gain_scale(12), 0.5);
  EXPECT_DOUBLE_EQ(p.gain_scale(13), 1.0);
  s = answered(), s.servo_error[12] = 0x20;
  v = p.update(kOk, s);  // still set: no second recovery
  EXPECT_EQ(v.recover_servo, -1);
  // An input-voltage alarm stops the walk but leaves the torque alone (not in the shutdown mask).
  FaultPolicy q(FaultParams{});
  for (int k = 0; k < 3; ++k) {
    io::RobotState low = answered();
    low.servo_error[3] = 0x01;
    q.update(kOk, low);
  }
  EXPECT_TRUE(q.verdict().stop_walking);
  EXPECT_EQ(q.verdict().recover_servo, -1);
  EXPECT_EQ(q.verdict().reason, "servo 4 (L_SHOULDER_ROLL) reports input voltage");
  // The angle-limit bit (a goal outside CW/CCW) is not an alarm.
  FaultPolicy r(FaultParams{});
  io::RobotState angle = answered();
  angle.servo_error[5] = 0x02;
  EXPECT_FALSE(r.update(kOk, angle).stop_walking);
}

TEST(FaultPolicy, PowerLossAndLinkLossEndTheRunAtOnceAndTheFirstFaultKeepsItsReason) {
  FaultPolicy p(FaultParams{});
  io::RobotState s = answered();
  s.dxl_power = false;
  const auto& v = p.update(kOk, s);
  EXPECT_TRUE(v.stop_now);
  EXPECT_EQ(v.kind, FaultKind::PowerLost);
  EXPECT_EQ(v.exit_code, 4);

  FaultPolicy q(FaultParams{});
  for (int k = 0; k < 3; ++k) {
    io::RobotState alarm = answered();
    alarm.servo_error[8] = 0x04;
    q.update(kOk, alarm);
  }
  EXPECT_FALSE(q.verdict().stop_now);
  io::RobotState good = answered();
  q.update(io::HwResult{io::HwStatus::LinkLost, "read /dev/ttyUSB0: Input/output error"}, good);
  EXPECT_TRUE(q.verdict().stop_now);
  EXPECT_EQ(q.verdict().exit_code, 6);
  EXPECT_EQ(q.verdict().reason,
            "servo 9 (R_HIP_ROLL) reports overheating: torque limit restored to 50 %, P gain scaled by 0.50; then lost the "
            "robot: read /dev/ttyUSB0: Input/output error");
}

TEST(FaultPolicy, ImpossibleReadingsAreDroppedAndLostOnesHeld) {
  FaultParams params;
  params.hold_periods = 5;
  FaultPolicy p(params);
  io::RobotState s = answered();
  s.position_rad[12] = 1.0;
  p.update(kOk, s);
  EXPECT_EQ(p.joint_age(12), 0);
  // Next period: servo 13 "moved" 0.5 rad in 10 ms (two bit errors the checksum missed).
  io::RobotState t = answered();
  t.position_rad[12] = 1.5;
  p.update(kOk, t);
  EXPECT_FALSE(t.joint_valid[12]);
  EXPECT_DOUBLE_EQ(t.position_rad[12], 1.0) << "the last good value stands in";
  EXPECT_EQ(p.counts().implausible, 1);
  EXPECT_EQ(p.joint_age(12), 1);
  EXPECT_TRUE(p.joint_fresh(12));
  // A plausible move is taken, also after missed periods (the bound grows with the age).
  io::RobotState u = answered();
  u.position_rad[12] = 1.3;
  p.update(kOk, u);
  EXPECT_TRUE(u.joint_valid[12]);
  EXPECT_EQ(p.joint_age(12), 0);
  // Silent for longer than hold_periods: no longer fresh.
  for (int k = 0; k < 6; ++k) {
    io::RobotState v = answered();
    v.joint_valid[12] = false;
    v.position_rad[12] = 0;
    p.update(kBusError, v);
    EXPECT_DOUBLE_EQ(v.position_rad[12], 1.3);
  }
  EXPECT_FALSE(p.joint_fresh(12));
  // A gyro step of 10 rad/s in one period is dropped; a small one is not.
  io::RobotState w = answered();
  w.angular_rate_rad_s = {10, 0, 0};
  p.update(kOk, w);
  EXPECT_FALSE(w.imu_valid);
  io::RobotState x = answered();
  x.angular_rate_rad_s = {0.5, 0, 0};
  p.update(kOk, x);
  EXPECT_TRUE(x.imu_valid);
}

TEST(FaultPolicy, ParamsAreChecked) {
  FaultParams p;
  EXPECT_EQ(validate(p), "");
  p.bus_failures = 0;
  EXPECT_NE(validate(p), "");
  p = {};
  p.alarm_torque_limit = 0;
  EXPECT_NE(validate(p), "");
}

}  // namespace
