#include "darwin/controller/leg_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::controller {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

using J = LegJoint;
constexpr Foot R = Foot::Right;
constexpr Foot L = Foot::Left;

// Servo IDs 7..18. Directions: darwin-op-model.md 7.3 (ROBOTIS Walking.cpp), limits: ROBOTIS
// CW/CCW from dynamixel-cm730-mx28.md 5.4, Webots min/max from darwin-op-model.md 3.3.
constexpr std::array<LegServoInfo, 12> kServos{{
    {7, "R_HIP_YAW", R, J::HipYaw, -1, {-123, 53}, {-2.42, 0.66}},
    {8, "L_HIP_YAW", L, J::HipYaw, -1, {-53, 123}, {-0.69, 2.50}},
    {9, "R_HIP_ROLL", R, J::HipRoll, -1, {-45, 59}, {-1.01, 1.01}},
    {10, "L_HIP_ROLL", L, J::HipRoll, -1, {-59, 45}, {-1.00, 0.93}},
    {11, "R_HIP_PITCH", R, J::HipPitch, +1, {-100, 29}, {-1.77, 0.45}},
    {12, "L_HIP_PITCH", L, J::HipPitch, -1, {-29, 100}, {-0.50, 1.68}},
    {13, "R_KNEE", R, J::Knee, +1, {-6, 130}, {-0.02, 2.25}},
    {14, "L_KNEE", L, J::Knee, -1, {-130, 6}, {-2.25, 0.03}},
    {15, "R_ANKLE_PITCH", R, J::AnklePitch, -1, {-72, 80}, {-1.24, 1.38}},
    {16, "L_ANKLE_PITCH", L, J::AnklePitch, +1, {-80, 72}, {-1.39, 1.22}},
    {17, "R_ANKLE_ROLL", R, J::AnkleRoll, +1, {-44, 63}, {-0.68, 1.04}},
    {18, "L_ANKLE_ROLL", L, J::AnkleRoll, +1, {-63, 44}, {-1.02, 0.60}},
}};

constexpr std::size_t servo_index(Foot side, LegJoint joint) {
  return static_cast<std::size_t>(static_cast<int>(joint) * 2 + (side == Foot::Left ? 1 : 0));
}

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

JointRange to_ik_range(const LegServoInfo& s, JointRange servo_rad) {
  // ik = dir * servo; a negative dir swaps the ends.
  return s.direction > 0 ? servo_rad : JointRange{-servo_rad.max, -servo_rad.min};
}

}  // namespace

const char* to_string(LegJoint j) {
  switch (j) {
    case J::HipYaw: return "hip_yaw";
    case J::HipRoll: return "hip_roll";
    case J::HipPitch: return "hip_pitch";
    case J::Knee: return "knee";
    case J::AnklePitch: return "ankle_pitch";
    case J::AnkleRoll: return "ankle_roll";
  }
  return "?";
}

const char* to_string(IkStatus s) {
  switch (s) {
    case IkStatus::Ok: return "ok";
    case IkStatus::NonFinite: return "non-finite pose";
    case IkStatus::OutOfReach: return "beyond leg reach";
    case IkStatus::TooClose: return "ankle too close to the hip";
    case IkStatus::Singular: return "singular hip orientation";
    case IkStatus::JointLimit: return "joint limit exceeded";
  }
  return "?";
}

std::string validate(const LegGeometry& g) {
  for (double v : {g.hip_x, g.hip_y, g.hip_z, g.thigh, g.calf, g.ankle_to_sole})
    if (!std::isfinite(v)) return "leg geometry: non-finite value";
  if (g.thigh <= 0 || g.calf <= 0) return "leg geometry: thigh and calf must be positive";
  if (g.ankle_to_sole < 0) return "leg geometry: ankle_to_sole must be >= 0";
  if (g.hip_y < 0) return "leg geometry: hip_y is the lateral offset magnitude, must be >= 0";
  return {};
}

std::span<const LegServoInfo, 12> leg_servo_table() { return kServos; }

const LegServoInfo& leg_servo(Foot side, LegJoint joint) { return kServos[servo_index(side, joint)]; }

std::array<double, 12> to_servo_angles(const LegAngles& left, const LegAngles& right) {
  std::array<double, 12> out{};
  for (int j = 0; j < kLegJointCount; ++j) {
    const auto joint = static_cast<LegJoint>(j);
    out[servo_index(Foot::Right, joint)] = ik_to_servo_angle(Foot::Right, joint, right[j]);
    out[servo_index(Foot::Left, joint)] = ik_to_servo_angle(Foot::Left, joint, left[j]);
  }
  return out;
}

LegJointLimits LegJointLimits::from_reference(LimitSource source) {
  LegJointLimits lim;
  for (const auto& s : kServos) {
    const JointRange rob{s.robotis_deg.min * kDeg, s.robotis_deg.max * kDeg};
    JointRange servo = s.webots_rad;
    if (source == LimitSource::RobotisFramework) servo = rob;
    if (source == LimitSource::Intersection)
      servo = {std::max(rob.min, s.webots_rad.min), std::min(rob.max, s.webots_rad.max)};
    auto& dst = s.side == Foot::Left ? lim.left : lim.right;
    dst[static_cast<std::size_t>(s.joint)] = to_ik_range(s, servo);
  }
  return lim;
}

Eigen::Isometry3d leg_forward_kinematics(Foot side, const LegAngles& q, const LegGeometry& g) {
  const Eigen::Matrix3d R1 = rot_z(q[0]) * rot_x(q[1]) * rot_y(q[2]);
  const Eigen::Matrix3d R2 = R1 * rot_y(q[3]);
  const Eigen::Matrix3d Rf = R2 * rot_y(q[4]) * rot_x(q[5]);
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d ankle = g.hip(side) + R1 * (g.thigh * down) + R2 * (g.calf * down);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Rf;
  T.translation() = ankle + Rf * (g.ankle_to_sole * down);
  return T;
}

IkResult leg_inverse_kinematics(Foot side, const Eigen::Isometry3d& sole, const LegGeometry& g,
                                const LegJointLimits* limits) {
  IkResult r;
  if (!sole.matrix().allFinite()) {
    r.status = IkStatus::NonFinite;
    return r;
  }
  const Eigen::Matrix3d Rf = sole.linear();
  const Eigen::Vector3d ankle = sole.translation() + Rf * Eigen::Vector3d(0, 0, g.ankle_to_sole);
  // Hip seen from the ankle, in the foot frame: v = Rx(-q6) Ry(-q5) w, with
  // w = (-L1 sin q4, 0, L2 + L1 cos q4) the hip in the shank frame.
  const Eigen::Vector3d v = Rf.transpose() * (g.hip(side) - ankle);
  const double L1 = g.thigh, L2 = g.calf;
  const double D = v.norm();
  if (D > (L1 + L2) * (1.0 + 1e-12)) {
    r.status = IkStatus::OutOfReach;
    return r;
  }
  if (D < std::abs(L1 - L2) + 1e-9) {
    r.status = IkStatus::TooClose;
    return r;
  }
  const double c4 = std::clamp((D * D - L1 * L1 - L2 * L2) / (2 * L1 * L2), -1.0, 1.0);
  const double q4 = std::acos(c4);
  const double q6 = std::atan2(v.y(), v.z());
  const double uz = std::hypot(v.y(), v.z());
  const double q5 = std::atan2(-L1 * std::sin(q4), L2 + L1 * c4) - std::atan2(v.x(), uz);
  // Hip: Rz(q1) Rx(q2) Ry(q3) = Rf Rx(-q6) Ry(-(q4 + q5)).
  const Eigen::Matrix3d Rh = Rf * rot_x(-q6) * rot_y(-(q4 + q5));
  const double c2 = std::hypot(Rh(0, 1), Rh(1, 1));
  if (c2 < 1e-9) {
    r.status = IkStatus::Singular;
    return r;
  }
  r.q = {std::atan2(-Rh(0, 1), Rh(1, 1)), std::atan2(Rh(2, 1), c2),
         std::atan2(-Rh(2, 0), Rh(2, 2)), q4, q5, q6};
  if (limits) {
    const auto& lim = limits->of(side);
    for (int j = 0; j < kLegJointCount; ++j) {
      if (!lim[static_cast<std::size_t>(j)].contains(r.q[static_cast<std::size_t>(j)])) {
        r.status = IkStatus::JointLimit;
        r.joint = j;
        return r;
      }
    }
  }
  return r;
}

}  // namespace darwin::controller
