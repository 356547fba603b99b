#pragma once
// Servo compliance compensation (feed-forward). An MX-28 holds its goal only through a P loop on
// torque, duty = P * error / (2 pi), so a joint that must carry a torque tau settles tau / K away
// from its goal, K = P * tau_stall / (2 pi) (12.7 N m/rad at P = 32, 12 V). Standing, the DARwIn-OP
// sags ~0.06 rad at the knees; in single support the stance hip roll gives ~0.1 rad and the pelvis
// drops towards the swing foot. This module estimates the static joint torques of the planned
// pose and returns goal offsets tau / K that cancel that sag (the physically grounded version of
// ROBOTIS' hip_pitch_offset / pelvis_offset).
//
// Load model (quasi-static, per leg, in the torso frame of the plan):
//  * ground reaction: the cart-table force f = m (a_x, a_y, g) (from the ZMP to the COM) acting at
//    the planned (model) ZMP; in single support the stance foot carries all of it, in double
//    support it is split by where the ZMP lies on the segment between the two sole centres;
//  * gravity of the leg's own links, lumped: hip links at the hip, thigh and shank at a fraction of
//    their length, ankle and foot at the ankle (darwin-op-model.md 5.1 masses).
// The torque each joint applies to its foot-side subtree balances the moment of those forces about
// the joint axis; the goal offset is that torque over K, clamped to +-max_offset.
#include <array>
#include <numbers>
#include <string>

#include "darwin/controller/leg_kinematics.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

namespace darwin::controller {

struct ComplianceParams {
  double gain = 1.0;            // 0 disables, 1 = full model compensation
  double total_mass = 2.925;    // kg, whole robot (darwin-op-model.md 5.1: 2.92532)
  double gravity = 9.81;
  // Per-leg lumped masses (kg): hip links (pelvY + pelv), thigh, shank, ankle + foot.
  std::array<double, 4> leg_mass{0.194, 0.119, 0.070, 0.246};
  double thigh_com_fraction = 0.68;  // from the hip towards the knee
  double shank_com_fraction = 0.58;  // from the knee towards the ankle
  // Servo stiffness per joint (N m/rad), IK joint order (hip yaw .. ankle roll), both legs.
  std::array<double, kLegJointCount> stiffness{12.73, 12.73, 12.73, 12.73, 12.73, 12.73};
  double max_offset = 0.2;      // rad, per joint
};
std::string validate(const ComplianceParams& p);  // empty when valid

// Firmware P-loop stiffness of an MX-28 (N m/rad) for a P gain register value.
inline double mx28_stiffness(double p_gain, double stall_torque) {
  return p_gain * stall_torque / (2.0 * std::numbers::pi);
}

struct ComplianceOffsets {
  LegAngles left{}, right{};          // goal offsets (rad), IK convention
  LegAngles torque_left{}, torque_right{};  // estimated joint torques (N m), IK convention
  double load_left = 0.5;             // share of the ground reaction on the left foot
};

// Share of the ground reaction the load model puts on the left foot: 1 / 0 in single support, in
// double support (and standing) where the model ZMP lies between the two soles.
double left_load_share(const TickOutput& out);

// Offsets for one pattern-generator output. No allocation.
ComplianceOffsets compliance_offsets(const TickOutput& out, const LegGeometry& geometry,
                                     const ComplianceParams& params);

// Servo angles (IDs 7..18) of `out` with the offsets added.
std::array<double, 12> compensated_servo_angles(const TickOutput& out, const ComplianceOffsets& c);

}  // namespace darwin::controller
