// The MX-28 model alone (no ODE): register scaling, DC-motor numbers, and the torque it hands ODE.
#include <gtest/gtest.h>

#include <cmath>

#include "darwin/sim/ode/mx28.hpp"

using namespace darwin::sim::ode;
using darwin::sim::ServoCommand;

TEST(Mx28, DcMotorConstantsGiveTheDataSheet) {
  const Mx28Params p;
  EXPECT_NEAR(p.stall_torque(12.0), 2.5, 0.005);
  EXPECT_NEAR(p.no_load_speed(12.0) * 60.0 / (2 * M_PI), 55.5, 0.5);  // data sheet 55 rpm
  EXPECT_NEAR(p.stall_torque(14.8), 3.1, 0.1);
  EXPECT_NEAR(p.stall_torque(11.1), 2.3, 0.1);
  EXPECT_NEAR(p.back_emf_damping(), 0.43, 0.01);
}

TEST(Mx28, RegisterGainScaling) {
  // P = 32: full duty at 4096/32 = 128 counts = 11.25 deg, i.e. 32/(2 pi) duty per rad.
  EXPECT_NEAR(Mx28Params::kp_duty_per_rad(32), 32.0 / (2 * M_PI), 1e-12);
  EXPECT_NEAR(1.0 / Mx28Params::kp_duty_per_rad(32), 11.25 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(Mx28Params::kp_duty_per_rad(128), 4 * Mx28Params::kp_duty_per_rad(32), 1e-12);
  EXPECT_DOUBLE_EQ(Mx28Params::ki_duty_per_rad_s(0), 0.0);
  EXPECT_DOUBLE_EQ(Mx28Params::kd_duty_per_rad_per_s(0), 0.0);
  EXPECT_GT(Mx28Params::kd_duty_per_rad_per_s(8), 0.0);
}

TEST(Mx28, SaturatedTorqueIsStallMinusBackEmf) {
  Mx28Params p;
  p.coulomb_friction = 0.0;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 1.0;
  EXPECT_NEAR(s.drive(c, true, 12.0, 0.0, 0.0, 0.001), 2.5, 0.01);  // stalled
  EXPECT_NEAR(s.duty(), 1.0, 1e-12);
  EXPECT_NEAR(s.drive(c, true, 12.0, 0.0, p.no_load_speed(12.0), 0.001), 0.0, 1e-9);  // at no-load speed
  EXPECT_NEAR(s.drive(c, true, 12.0, 0.0, 1.0, 0.001), 2.5 - p.back_emf_damping(), 0.01);  // back-EMF b = 0.43
  EXPECT_DOUBLE_EQ(s.motor_torque(), s.output_torque());  // no losses configured
}

TEST(Mx28, UnsaturatedTorqueIsPStiffnessMinusDamping) {
  Mx28Params p;
  p.coulomb_friction = 0.0;
  p.quantize_feedback = false;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 0.05;
  c.d_gain = 8;
  const double kp = p.stall_torque(12.0) * 32 / (2 * M_PI);  // 12.7 N*m/rad at P = 32
  EXPECT_NEAR(kp, 12.7, 0.05);
  EXPECT_NEAR(s.drive(c, true, 12.0, 0.0, 0.0, 0.001), kp * 0.05, 1e-9);
  const double damping = p.back_emf_damping() + p.stall_torque(12.0) * Mx28Params::kd_duty_per_rad_per_s(8);
  EXPECT_NEAR(s.drive(c, true, 12.0, 0.0, 0.1, 0.001), kp * 0.05 - damping * 0.1, 1e-6);
}

TEST(Mx28, TorqueLimitAndPowerOff) {
  Mx28Params p;
  p.coulomb_friction = 0.0;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 1.0;
  c.torque_limit_fraction = 0.25;
  EXPECT_NEAR(s.drive(c, true, 12.0, 0.0, 0.0, 0.001), 0.625, 0.01);
  // unpowered: the H-bridge coasts, no drive and no back-EMF braking
  EXPECT_DOUBLE_EQ(s.drive(c, false, 12.0, 0.0, 3.0, 0.001), 0.0);
  // ... but the gear friction remains: Coulomb, smoothed over +-w_s
  p.coulomb_friction = 0.03;
  s.set_params(p);
  EXPECT_NEAR(s.drive(c, false, 12.0, 0.0, 3.0, 0.001), -0.03, 1e-12);
  EXPECT_NEAR(s.drive(c, false, 12.0, 0.0, -0.5 * p.friction_smoothing_rad_s, 0.001), 0.015, 1e-12);
  // configured as a short brake, the back-EMF brakes the limp joint
  p.back_emf_when_limp = true;
  s.set_params(p);
  EXPECT_NEAR(s.drive(c, false, 12.0, 0.0, 3.0, 0.001), -0.03 - 3.0 * p.back_emf_damping(), 1e-9);
}

TEST(Mx28, BacklashGapLeavesOnlyFriction) {
  Mx28Params p;
  p.backlash_rad = 0.01;
  Mx28Servo s(p);
  s.reset(0.0);  // gear centred in the play
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 0.5;
  // The gear has to cross half the play before the teeth touch: meanwhile only bearing friction.
  EXPECT_FALSE(s.drive(c, true, 12.0, 0.0, 0.0, 0.001) > 0.0);
  EXPECT_FALSE(s.engaged());
  for (int i = 0; i < 10 && !s.engaged(); ++i) s.drive(c, true, 12.0, 0.0, 0.0, 0.001);
  EXPECT_TRUE(s.engaged());
  EXPECT_NEAR(s.drive(c, true, 12.0, 0.0, 0.0, 0.001), 2.5, 0.01);
}

TEST(Mx28, MovingSpeedRampsTheSetPoint) {
  Mx28Params p;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 1.0;
  c.moving_speed_rad_s = 2.0;
  for (int i = 0; i < 100; ++i) s.drive(c, true, 12.0, 0.0, 0.0, 0.001);
  EXPECT_NEAR(s.setpoint(), 0.2, 1e-9);
}

TEST(Mx28, QuantisesToEncoderCounts) {
  Mx28Servo s;
  const double step = 2 * M_PI / 4096;
  EXPECT_DOUBLE_EQ(s.quantize(0.4 * step), 0.0);
  EXPECT_DOUBLE_EQ(s.quantize(0.6 * step), step);
}
