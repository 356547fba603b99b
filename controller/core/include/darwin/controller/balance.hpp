#pragma once
// Trunk-attitude balance feedback (the ROBOTIS walking engine's gyro balance, generalised to a PD
// on the trunk tilt). The plan assumes the trunk holds its planned roll/pitch; when the robot rocks
// on the stance foot the IMU sees it first. Each leg joint gets a goal offset
//   dq = k_angle * (tilt - planned tilt) + k_rate * trunk rate
// about the matching axis (roll for hip roll / ankle roll, pitch for hip pitch / knee / ankle pitch),
// IK convention. With the foot on the ground a positive hip roll, ankle roll or ankle pitch offset
// turns the trunk the negative way about that axis, so positive gains oppose the motion.
// The offsets are clamped to +-max_offset per joint. All gains 0 (the default) disables it.
//
// Swing-leg ground-frame compensation (swing_hip_roll): the swing foot is planned in a torso frame
// that is assumed upright. When the trunk rolls by e towards the swing side (the stance hip roll
// gives under the load), the swing leg rolls with it, its foot moves inwards and drops, and it
// touches down early. Rolling the swing leg back by the measured roll error at its hip,
//   dq_hip_roll(swing) = -(k_angle * e + k_rate * rate) * swing share,
// keeps the swing leg's direction (and the foot's tilt) where the plan put it in the world; k_angle
// = 1 is the full geometric correction. The swing share is 1 - the leg's load share (0 in double
// support with the weight split, 1 for the foot in the air).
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
  BalanceGains swing_hip_roll;                      // fed by roll, swing leg only (see above)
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
