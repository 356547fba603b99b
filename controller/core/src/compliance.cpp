#include "darwin/controller/compliance.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::controller {
namespace {

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

// Joint torques (IK convention, applied by each joint to its foot-side subtree) that hold one leg
// in pose q against a ground force f at cop and the leg's own weight; all in the torso frame.
LegAngles leg_torques(Foot side, const LegAngles& q, const LegGeometry& g, const ComplianceParams& p,
                      const Eigen::Vector3d& gravity, const Eigen::Vector3d& cop,
                      const Eigen::Vector3d& f) {
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d R0 = rot_z(q[0]);
  const Eigen::Matrix3d R1 = R0 * rot_x(q[1]) * rot_y(q[2]);
  const Eigen::Matrix3d R2 = R1 * rot_y(q[3]);
  const Eigen::Vector3d hip = g.hip(side);
  const Eigen::Vector3d knee = hip + R1 * (g.thigh * down);
  const Eigen::Vector3d ankle = knee + R2 * (g.calf * down);
  const std::array<Eigen::Vector3d, kLegJointCount> axis{
      Eigen::Vector3d::UnitZ(), R0 * Eigen::Vector3d::UnitX(), R1 * Eigen::Vector3d::UnitY(),
      R1 * Eigen::Vector3d::UnitY(), R2 * Eigen::Vector3d::UnitY(),
      R2 * rot_y(q[4]) * Eigen::Vector3d::UnitX()};
  const std::array<Eigen::Vector3d, kLegJointCount> at{hip, hip, hip, knee, ankle, ankle};
  // Loads: (point, force, first joint index whose child side does NOT contain it).
  struct Load {
    Eigen::Vector3d r, f;
    int below;  // the load is on the foot side of joints 0 .. below-1
  };
  const std::array<Load, 5> loads{{
      {hip, p.leg_mass[0] * gravity, 3},
      {hip + p.thigh_com_fraction * (knee - hip), p.leg_mass[1] * gravity, 3},
      {knee + p.shank_com_fraction * (ankle - knee), p.leg_mass[2] * gravity, 4},
      {ankle, p.leg_mass[3] * gravity, 6},
      {cop, f, 6},
  }};
  LegAngles tau{};
  for (int j = 0; j < kLegJointCount; ++j) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const Load& l : loads)
      if (j < l.below) m += (l.r - at[j]).cross(l.f);
    tau[j] = -axis[j].dot(m);
  }
  return tau;
}

}  // namespace

double left_load_share(const TickOutput& out) {
  if (out.phase == GaitPhase::SingleSupport && out.support != Support::Both)
    return out.support == Support::Left ? 1.0 : 0.0;
  const Eigen::Vector2d cl = out.left_foot.position.head<2>(), cr = out.right_foot.position.head<2>();
  const Eigen::Vector2d lr = cl - cr;
  const double n2 = lr.squaredNorm();
  return n2 > 1e-12 ? std::clamp((out.zmp_model - cr).dot(lr) / n2, 0.0, 1.0) : 0.5;
}

std::string validate(const ComplianceParams& p) {
  if (!std::isfinite(p.gain) || p.gain < 0 || p.gain > 2) return "compliance: gain must be in [0, 2]";
  if (!std::isfinite(p.total_mass) || p.total_mass <= 0) return "compliance: total mass must be positive";
  if (!std::isfinite(p.gravity) || p.gravity <= 0) return "compliance: gravity must be positive";
  double legs = 0;
  for (double m : p.leg_mass) {
    if (!std::isfinite(m) || m < 0) return "compliance: leg masses must be >= 0";
    legs += m;
  }
  if (2 * legs >= p.total_mass) return "compliance: the two legs must weigh less than the robot";
  for (double f : {p.thigh_com_fraction, p.shank_com_fraction})
    if (!std::isfinite(f) || f < 0 || f > 1) return "compliance: COM fractions must be in [0, 1]";
  for (double k : p.stiffness)
    if (!std::isfinite(k) || k <= 0) return "compliance: stiffness must be positive (a P gain of 0 cannot be compensated)";
  if (!std::isfinite(p.max_offset) || p.max_offset < 0) return "compliance: max_offset must be >= 0";
  return {};
}

ComplianceOffsets compliance_offsets(const TickOutput& out, const LegGeometry& g,
                                     const ComplianceParams& p) {
  ComplianceOffsets c;
  const Eigen::Matrix3d Rt = out.torso.linear();
  const Eigen::Isometry3d inv = out.torso.inverse();
  const Eigen::Vector3d gravity = Rt.transpose() * Eigen::Vector3d(0, 0, -p.gravity);
  // Cart-table ground reaction: m (a + g) through the model ZMP.
  const Eigen::Vector3d f_world(p.total_mass * out.com_acceleration.x(),
                                p.total_mass * out.com_acceleration.y(), p.total_mass * p.gravity);
  const Eigen::Vector2d zmp = out.zmp_model;
  const Eigen::Vector2d cl = out.left_foot.position.head<2>(), cr = out.right_foot.position.head<2>();
  const double s = left_load_share(out);
  // Each foot's CoP: its sole centre plus the ZMP's offset from the split point (the two CoPs then
  // average back to the ZMP); in single support the stance CoP is the ZMP itself.
  const Eigen::Vector2d residual = zmp - (cr + s * (cl - cr));
  const Eigen::Vector2d cop_l = cl + residual, cop_r = cr + residual;
  const Eigen::Vector3d f = Rt.transpose() * f_world;
  c.load_left = s;
  c.torque_left = leg_torques(Foot::Left, out.left_leg, g, p, gravity,
                              inv * Eigen::Vector3d(cop_l.x(), cop_l.y(), 0), s * f);
  c.torque_right = leg_torques(Foot::Right, out.right_leg, g, p, gravity,
                               inv * Eigen::Vector3d(cop_r.x(), cop_r.y(), 0), (1 - s) * f);
  for (int j = 0; j < kLegJointCount; ++j) {
    const double k = p.stiffness[j];
    c.left[j] = std::clamp(p.gain * c.torque_left[j] / k, -p.max_offset, p.max_offset);
    c.right[j] = std::clamp(p.gain * c.torque_right[j] / k, -p.max_offset, p.max_offset);
  }
  return c;
}

std::array<double, 12> compensated_servo_angles(const TickOutput& out, const ComplianceOffsets& c) {
  LegAngles l = out.left_leg, r = out.right_leg;
  for (int j = 0; j < kLegJointCount; ++j) l[j] += c.left[j], r[j] += c.right[j];
  return to_servo_angles(l, r);
}

}  // namespace darwin::controller
