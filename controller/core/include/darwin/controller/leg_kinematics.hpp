#pragma once
// DARwIn-OP leg kinematics, analytic (darwin-op-model.md sections 3 and 5.2).
//
// IK convention (used by everything in this library): torso frame x forward, y left, z up; the six
// joints of a leg in chain order are
//   hip yaw (about z), hip roll (about x), hip pitch (about y), knee (about y),
//   ankle pitch (about y), ankle roll (about x),
// each a right-hand rotation about that torso axis at the zero pose, so knee flexion is positive,
// and both legs use the same signs (a mirror-symmetric pose has opposite roll/yaw angles).
//
// Servo convention (what the MX-28s see, darwin-op-model.md section 7): servo angle positive =
// right-hand rotation of the child about the world axis listed in table 5.2; servo value =
// 2048 + angle_deg * 11.378. The two are related by servo = dir * ik with the ROBOTIS dir table
// (section 7.3), which is exactly "table-5.2 axis = dir * IK axis" for all 12 leg joints.
//
// The "sole" pose is the frame on the ground directly below the ankle axis: it is the ankle
// pitch/roll intersection moved ankle_to_sole along the foot's -z.
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <string>

#include "darwin/controller/types.hpp"

namespace darwin::controller {

enum class LegJoint : int { HipYaw = 0, HipRoll, HipPitch, Knee, AnklePitch, AnkleRoll };
inline constexpr int kLegJointCount = 6;
using LegAngles = std::array<double, kLegJointCount>;
const char* to_string(LegJoint j);

struct LegGeometry {
  // Hip roll/pitch/yaw intersection in the torso frame: (hip_x, +-hip_y, hip_z).
  double hip_x = -0.005;
  double hip_y = 0.037;
  double hip_z = -0.1222;
  double thigh = 0.093;          // hip -> knee
  double calf = 0.093;           // knee -> ankle
  double ankle_to_sole = 0.0335; // ankle axis -> sole plane

  Eigen::Vector3d hip(Foot f) const { return {hip_x, side_sign(f) * hip_y, hip_z}; }
};
std::string validate(const LegGeometry& g);  // empty when valid

struct JointRange {
  double min = 0;
  double max = 0;
  bool contains(double v, double tol = 1e-9) const { return v >= min - tol && v <= max + tol; }
};

// Reference data for the 12 leg servos, in the servo convention (ID order 7..18).
struct LegServoInfo {
  int id;
  const char* name;           // ROBOTIS JointData name
  Foot side;
  LegJoint joint;
  int direction;              // servo = direction * ik
  JointRange robotis_deg;     // ROBOTIS framework CW/CCW limits (dynamixel-cm730-mx28.md 5.4)
  JointRange webots_rad;      // Webots RotationalMotor limits (darwin-op-model.md 3.3 / 5.2)
};
std::span<const LegServoInfo, 12> leg_servo_table();
const LegServoInfo& leg_servo(Foot side, LegJoint joint);

inline double ik_to_servo_angle(Foot side, LegJoint joint, double ik) {
  return leg_servo(side, joint).direction * ik;
}
inline double servo_to_ik_angle(Foot side, LegJoint joint, double servo) {
  return leg_servo(side, joint).direction * servo;  // direction is +-1
}
// Both legs' IK angles -> 12 servo angles ordered by servo ID 7..18 (R,L interleaved).
std::array<double, 12> to_servo_angles(const LegAngles& left, const LegAngles& right);

enum class LimitSource { RobotisFramework, Webots, Intersection };

// Joint limits in the IK convention (radians), derived from the servo tables.
struct LegJointLimits {
  std::array<JointRange, kLegJointCount> left{};
  std::array<JointRange, kLegJointCount> right{};

  const std::array<JointRange, kLegJointCount>& of(Foot f) const {
    return f == Foot::Left ? left : right;
  }
  static LegJointLimits from_reference(LimitSource source = LimitSource::Intersection);
};

enum class IkStatus { Ok, NonFinite, OutOfReach, TooClose, Singular, JointLimit };
const char* to_string(IkStatus s);

struct IkResult {
  IkStatus status = IkStatus::Ok;
  LegAngles q{};
  int joint = -1;  // index of the first joint outside its limits (JointLimit only)
  bool ok() const { return status == IkStatus::Ok; }
};

// Sole pose in the torso frame.
Eigen::Isometry3d leg_forward_kinematics(Foot side, const LegAngles& q,
                                         const LegGeometry& geometry = {});

// Analytic IK for a sole pose in the torso frame. Picks the knee-forward branch (knee >= 0) with
// |hip roll| < 90 deg and the hip above the ankle in the foot frame. Never returns NaN: poses
// beyond reach, degenerate poses and (if `limits` is given) joint-limit violations are reported
// in `status`; `q` then holds the unclamped solution where one exists.
IkResult leg_inverse_kinematics(Foot side, const Eigen::Isometry3d& sole_in_torso,
                                const LegGeometry& geometry = {},
                                const LegJointLimits* limits = nullptr);

}  // namespace darwin::controller
