#pragma once
// Trunk-attitude balance feedback (the ROBOTIS walking engine's gyro balance, generalised to a PD
// on the trunk tilt). The plan assumes the trunk holds its planned roll/pitch; when the robot rocks
// on the stance foot the IMU sees it first. Each leg joint gets a goal offset
//   dq = k_angle * (tilt - planned tilt) + k_rate * trunk rate
// about the matching axis (roll for hip roll / ankle roll, pitch for hip pitch / knee / ankle pitch),
// IK convention. With the foot on the ground a positive hip roll, ankle roll or ankle pitch offset
// turns the trunk the negative way about that axis, so positive gains oppose the motion.
// The offsets are clamped to +-max_offset per joint. All gains 0 (the default) disables it.
#include <string>

#include "darwin/controller/leg_kinematics.hpp"

namespace darwin::controller {

struct BalanceGains {
  double angle = 0;  // rad of joint offset per rad of trunk tilt error
  double rate = 0;   // rad of joint offset per rad/s of trunk rate (s)
};

struct BalanceParams {
  BalanceGains hip_roll, ankle_roll;                // fed by roll
  BalanceGains hip_pitch, knee, ankle_pitch;        // fed by pitch
  double max_offset = 0.15;                         // rad per joint
  bool stance_only = false;  // true: roll terms only on the loaded leg(s), weighted by load share
};
std::string validate(const BalanceParams& p);

struct TrunkAttitude {
  double roll = 0, pitch = 0;            // measured (rad), x forward / y left, pitch > 0 nose down
  double roll_rate = 0, pitch_rate = 0;  // rad/s about the trunk x and y axes
  double planned_roll = 0, planned_pitch = 0;
};

struct BalanceOffsets {
  LegAngles left{}, right{};
};

// load_left: share of the weight on the left foot (0..1), used when stance_only.
BalanceOffsets balance_offsets(const TrunkAttitude& a, const BalanceParams& p, double load_left = 0.5);

}  // namespace darwin::controller
