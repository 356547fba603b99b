#include "darwin/controller/swing_feedback.hpp"

#include <algorithm>
#include <cmath>

#include "darwin/controller/compliance.hpp"

namespace darwin::controller {
namespace {

// Shank (below the knee, above the ankle pitch) orientation in the torso frame.
Eigen::Matrix3d shank(Foot side, const LegAngles& q, const LegGeometry& g) {
  return leg_forward_kinematics(side, q, g).linear() *
         Eigen::AngleAxisd(-q[static_cast<int>(LegJoint::AnkleRoll)], Eigen::Vector3d::UnitX()).matrix() *
         Eigen::AngleAxisd(-q[static_cast<int>(LegJoint::AnklePitch)], Eigen::Vector3d::UnitY()).matrix();
}

}  // namespace

std::string validate(const SwingFeedbackParams& p) {
  for (double v : {p.placement, p.leveling, p.tilt})
    if (!std::isfinite(v) || v < 0 || v > 1) return "swing feedback: placement, leveling and tilt must be in [0, 1]";
  for (double v : {p.sole_front, p.sole_back, p.sole_outer, p.sole_inner})
    if (!std::isfinite(v) || v < 0 || v > 0.2) return "swing feedback: the sole's edges must be within [0, 0.2] m";
  return {};
}

SwingFootFeedback::SwingFootFeedback(const SwingFeedbackParams& params, const LegGeometry& geometry, LimitSource limits)
    : params_(params), geometry_(geometry), limits_(LegJointLimits::from_reference(limits)) {}

Eigen::Isometry3d SwingFootFeedback::sole_tilt(Foot stance, const Eigen::Isometry3d& stance_planned,
                                                const TrunkTilt& tilt) const {
  // The trunk's tilt error E (torso frame) is the stance sole's as well (the stance leg holds its
  // joints), seen in the sole's frame: R = S^-1 E S.
  const Eigen::Matrix3d e = (Eigen::AngleAxisd(tilt.pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(tilt.roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const Eigen::Matrix3d r = stance_planned.linear().transpose() * e * stance_planned.linear();
  // It turns about the edge it tips over: the toe when nose down, the side the trunk goes down to.
  const Eigen::Vector3d up = r.transpose().col(2);  // world up in the tilted sole: its x, y point uphill
  const double outward = side_sign(stance);         // +y is outward for the left sole
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  c.x() = up.x() < 0 ? params_.sole_front : -params_.sole_back;
  c.y() = up.y() * outward < 0 ? outward * params_.sole_outer : -outward * params_.sole_inner;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = c - r * c;
  return t;
}

LegAngles SwingFootFeedback::corrected(Foot side, double w, const LegAngles& plan, const LegAngles& plan_other,
                                       const LegAngles& measured, const LegAngles& measured_other,
                                       const TrunkTilt* tilt) const {
  LegAngles q = plan;
  const Foot stance = other(side);
  if (params_.placement > 0) {
    const Eigen::Isometry3d planned = leg_forward_kinematics(side, plan, geometry_);
    const Eigen::Isometry3d stance_planned = leg_forward_kinematics(stance, plan_other, geometry_);
    // The swing pose relative to the stance sole as planned (flat in the world), put on the stance
    // sole where its encoders place it; tilted, first turned back by the sole's tilt about its edge.
    Eigen::Isometry3d relative = stance_planned.inverse() * planned;
    if (tilt && params_.tilt > 0) {
      TrunkTilt share{params_.tilt * tilt->roll, params_.tilt * tilt->pitch};
      relative = sole_tilt(stance, stance_planned, share).inverse() * relative;
    }
    const Eigen::Isometry3d on_stance = leg_forward_kinematics(stance, measured_other, geometry_) * relative;
    const double a = w * params_.placement;
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.translation() = planned.translation() + a * (on_stance.translation() - planned.translation());
    target.linear() = Eigen::Quaterniond(planned.linear()).slerp(a, Eigen::Quaterniond(on_stance.linear())).toRotationMatrix();
    const IkResult ik = leg_inverse_kinematics(side, target, geometry_, &limits_);
    if (ik.ok()) q = ik.q;  // else the plan: never a goal the IK refuses
  }
  if (params_.leveling > 0) {
    const int ap = static_cast<int>(LegJoint::AnklePitch), ar = static_cast<int>(LegJoint::AnkleRoll);
    // The target sole normal in the measured shank's frame; ankle pitch a then roll b give the normal
    // Ry(a) Rx(b) z = (sin a cos b, -sin b, cos a cos b).
    const Eigen::Vector3d n = shank(side, measured, geometry_).transpose() * leg_forward_kinematics(side, q, geometry_).linear().col(2);
    const double a = std::atan2(n.x(), n.z()), b = std::atan2(-n.y(), std::hypot(n.x(), n.z()));
    const double k = w * params_.leveling;
    q[ap] += k * (a - q[ap]);
    q[ar] += k * (b - q[ar]);
  }
  return q;
}

LegTargets SwingFootFeedback::update(const TickOutput& out, const LegAngles& measured_left, const LegAngles& measured_right,
                                     const TrunkTilt* tilt) {
  LegTargets t{out.left_leg, out.right_leg};
  const double share_left = left_load_share(out);
  double w_left = 0, w_right = 0;
  switch (out.phase) {
    case GaitPhase::SingleSupport:
      stepped_ = true;
      w_left = 1 - share_left, w_right = share_left;  // 1 / 0
      break;
    case GaitPhase::DoubleSupport:
      if (stepped_ && out.support != Support::Both) {
        w_left = 1 - share_left, w_right = share_left;
        break;
      }
      [[fallthrough]];
    case GaitPhase::Standing:
      w_left = std::max(0.0, 1 - 2 * share_left), w_right = std::max(0.0, 2 * share_left - 1);
      if (out.phase == GaitPhase::Standing) stepped_ = false;
      break;
  }
  weight_left_ = w_left, weight_right_ = w_right;
  if (params_.placement <= 0 && params_.leveling <= 0) return t;
  if (w_left > 0) t.left = corrected(Foot::Left, w_left, out.left_leg, out.right_leg, measured_left, measured_right, tilt);
  if (w_right > 0) t.right = corrected(Foot::Right, w_right, out.right_leg, out.left_leg, measured_right, measured_left, tilt);
  return t;
}

}  // namespace darwin::controller
