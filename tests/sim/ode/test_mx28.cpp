// The MX-28 model alone (no ODE): register scaling, DC-motor numbers, and the motor row it hands ODE.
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

namespace {
// Torque the row applies if the joint ends the step at `w_next`: (vel - w_next)/cfm.
double row_torque(const MotorRow& r, double w_next) { return (r.target_velocity - w_next) / r.cfm; }
}  // namespace

TEST(Mx28, SaturatedRowIsStallMinusBackEmf) {
  Mx28Params p;
  p.armature_mode = ArmatureMode::None;
  p.coulomb_friction = 0.0;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 1.0;
  const MotorRow r = s.plan(c, true, 12.0, 0.0, 0.0, 0.001);
  ASSERT_TRUE(r.active);
  EXPECT_NEAR(s.duty(), 1.0, 1e-12);
  EXPECT_NEAR(row_torque(r, 0.0), 2.5, 0.01);                         // stalled
  EXPECT_NEAR(row_torque(r, p.no_load_speed(12.0)), 0.0, 1e-9);       // at no-load speed
  EXPECT_NEAR(1.0 / r.cfm, p.back_emf_damping(), 1e-9);               // implicit damping = b
}

TEST(Mx28, UnsaturatedRowIsPStiffnessPlusImplicitDamping) {
  Mx28Params p;
  p.armature_mode = ArmatureMode::None;
  p.coulomb_friction = 0.0;
  p.quantize_feedback = false;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 0.05;
  c.d_gain = 8;
  const MotorRow r = s.plan(c, true, 12.0, 0.0, 0.0, 0.001);
  const double kp = 2.5 * 32 / (2 * M_PI);
  EXPECT_NEAR(row_torque(r, 0.0), kp * 0.05, 1e-3);
  const double c_expected = p.back_emf_damping() + p.stall_torque(12.0) * Mx28Params::kd_duty_per_rad_per_s(8);
  EXPECT_NEAR(1.0 / r.cfm, c_expected, 1e-6);
}

TEST(Mx28, TorqueLimitAndPowerOff) {
  Mx28Params p;
  p.armature_mode = ArmatureMode::None;
  p.coulomb_friction = 0.0;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 1.0;
  c.torque_limit_fraction = 0.25;
  MotorRow r = s.plan(c, true, 12.0, 0.0, 0.0, 0.001);
  EXPECT_NEAR(row_torque(r, 0.0), 0.625, 0.01);
  // unpowered: no drive at all (coast), only friction if any
  r = s.plan(c, false, 12.0, 0.0, 0.0, 0.001);
  EXPECT_FALSE(r.active);
  p.coulomb_friction = 0.03;
  s.set_params(p);
  r = s.plan(c, false, 12.0, 0.0, 0.0, 0.001);
  ASSERT_TRUE(r.active);
  EXPECT_DOUBLE_EQ(r.target_velocity, 0.0);
  EXPECT_DOUBLE_EQ(r.fmax, 0.03);  // an exact Coulomb constraint
}

TEST(Mx28, JointRowArmatureResistsAcceleration) {
  Mx28Params p;
  p.armature_mode = ArmatureMode::JointRow;
  p.coulomb_friction = 0.0;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 1.0;
  const double h = 0.001;
  const MotorRow r = s.plan(c, true, 12.0, 0.0, 2.0, h);
  // staying at 2 rad/s: only the electrical torque; changing the speed by dw costs J*dw/h more
  const double tau_same = row_torque(r, 2.0);
  EXPECT_NEAR(tau_same, p.stall_torque(12.0) - p.back_emf_damping() * 2.0, 1e-6);
  EXPECT_NEAR(row_torque(r, 2.1) - tau_same, -(p.back_emf_damping() + p.armature / h) * 0.1, 1e-6);
}

TEST(Mx28, MovingSpeedRampsTheSetPoint) {
  Mx28Params p;
  Mx28Servo s(p);
  s.reset(0.0);
  ServoCommand c;
  c.torque_enabled = true;
  c.goal_position_rad = 1.0;
  c.moving_speed_rad_s = 2.0;
  for (int i = 0; i < 100; ++i) s.plan(c, true, 12.0, 0.0, 0.0, 0.001);
  EXPECT_NEAR(s.setpoint(), 0.2, 1e-9);
}

TEST(Mx28, QuantisesToEncoderCounts) {
  Mx28Servo s;
  const double step = 2 * M_PI / 4096;
  EXPECT_DOUBLE_EQ(s.quantize(0.4 * step), 0.0);
  EXPECT_DOUBLE_EQ(s.quantize(0.6 * step), step);
}
