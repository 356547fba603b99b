#pragma once
// The 20 servos as darwin-sim's ground truth names them (the q_<NAME> columns) against the joints of
// assets/darwin-op.urdf that darwin-view's page moves. Written out here on purpose (darwin-view reads no
// YAML); tests/hil/view checks it against assets/darwin-op-servos.yaml, which sim/ode loads.
//
// darwin-sim logs servo angles: q = (value - 2048) * 2 pi / 4096 (sim/ode model.cpp, servo_from_joint).
// The URDF joint angle is   joint = sign * (q - offset_rad)   (darwin-op-servos.yaml's convention);
// today every sign is +1 and every offset 0, because the URDF axes are the servo axes.
#include <array>
#include <string_view>

namespace darwin::view {

struct ServoJoint {
  int id;                  // Dynamixel ID 1..20
  std::string_view servo;  // ROBOTIS name: the log column is "q_" + servo
  std::string_view joint;  // URDF joint
  double sign;             // +1 or -1
  double offset_rad;       // servo angle at which the URDF joint angle is zero
};

inline constexpr std::array<ServoJoint, 20> kServoJoints{{
    {1, "R_SHOULDER_PITCH", "ShoulderR", 1, 0.0},
    {2, "L_SHOULDER_PITCH", "ShoulderL", 1, 0.0},
    {3, "R_SHOULDER_ROLL", "ArmUpperR", 1, 0.0},
    {4, "L_SHOULDER_ROLL", "ArmUpperL", 1, 0.0},
    {5, "R_ELBOW", "ArmLowerR", 1, 0.0},
    {6, "L_ELBOW", "ArmLowerL", 1, 0.0},
    {7, "R_HIP_YAW", "PelvYR", 1, 0.0},
    {8, "L_HIP_YAW", "PelvYL", 1, 0.0},
    {9, "R_HIP_ROLL", "PelvR", 1, 0.0},
    {10, "L_HIP_ROLL", "PelvL", 1, 0.0},
    {11, "R_HIP_PITCH", "LegUpperR", 1, 0.0},
    {12, "L_HIP_PITCH", "LegUpperL", 1, 0.0},
    {13, "R_KNEE", "LegLowerR", 1, 0.0},
    {14, "L_KNEE", "LegLowerL", 1, 0.0},
    {15, "R_ANKLE_PITCH", "AnkleR", 1, 0.0},
    {16, "L_ANKLE_PITCH", "AnkleL", 1, 0.0},
    {17, "R_ANKLE_ROLL", "FootR", 1, 0.0},
    {18, "L_ANKLE_ROLL", "FootL", 1, 0.0},
    {19, "HEAD_PAN", "Neck", 1, 0.0},
    {20, "HEAD_TILT", "Head", 1, 0.0},
}};

inline double joint_angle(const ServoJoint& s, double servo_angle_rad) { return s.sign * (servo_angle_rad - s.offset_rad); }

}  // namespace darwin::view
