#include "held_trunk.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace darwin::sim::ode {

Progress smooth_progress(double tau, double T, double ramp) {
  if (!(T > 0.0)) return {1.0, 0.0};
  ramp = std::clamp(ramp, 0.0, 0.5 * T);
  tau = std::clamp(tau, 0.0, T);
  const double peak = 1.0 / (T - ramp);  // the ramps together cover one ramp's time at full rate
  // s within a rising ramp after x seconds: peak * (x/2 - ramp/(2 pi) sin(pi x / ramp)).
  auto ramp_s = [&](double x) { return ramp > 0.0 ? peak * (0.5 * x - ramp / (2.0 * M_PI) * std::sin(M_PI * x / ramp)) : 0.0; };
  auto ramp_rate = [&](double x) { return ramp > 0.0 ? peak * 0.5 * (1.0 - std::cos(M_PI * x / ramp)) : peak; };
  if (tau < ramp) return {ramp_s(tau), ramp_rate(tau)};
  if (tau > T - ramp) {
    const double x = T - tau;
    return {1.0 - ramp_s(x), ramp_rate(x)};
  }
  return {peak * (0.5 * ramp + (tau - ramp)), peak};
}

int HeldTrunk::segment_at(double t) const {
  for (size_t k = 0; k < segments_.size(); ++k) {
    const auto& h = segments_[k];
    if (t + 1e-12 >= h.start_s && t + 1e-12 < h.start_s + h.duration_s) return static_cast<int>(k);
  }
  return -1;
}

void HeldTrunk::begin(int k, const Eigen::Isometry3d& from) {
  current_ = k;
  from_ = from;
  const HoldSegment& h = segments_[k];
  world_rotation_ = Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitZ());
  if (h.motion == HoldSegment::Motion::Pose)
    world_rotation_ = Eigen::AngleAxisd(h.orientation.toRotationMatrix() * from.linear().transpose());
  target_position_ = from.translation();
  if (h.height_m) target_position_.z() = *h.height_m;
}

Eigen::Isometry3d HeldTrunk::pose_at(double t) const {
  if (current_ < 0) return from_;
  const HoldSegment& h = segments_[current_];
  const double s = smooth_progress(t - h.start_s, h.move_s, h.ramp_s).s;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  switch (h.motion) {
    case HoldSegment::Motion::Still: T.linear() = from_.linear(); break;
    case HoldSegment::Motion::Pose:
      T.linear() = Eigen::AngleAxisd(s * world_rotation_.angle(), world_rotation_.axis()).toRotationMatrix() * from_.linear();
      break;
    case HoldSegment::Motion::Turn:
      T.linear() = from_.linear() * Eigen::AngleAxisd(s * h.turn_rad, Eigen::Vector3d::Unit(h.turn_axis)).toRotationMatrix();
      break;
  }
  T.translation() = from_.translation() + s * (target_position_ - from_.translation());
  return T;
}

std::string HeldTrunk::describe(int k) const {
  const HoldSegment& h = segments_[k];
  std::ostringstream d;
  d << "held[" << k << "]: ";
  switch (h.motion) {
    case HoldSegment::Motion::Still: d << "still"; break;
    case HoldSegment::Motion::Pose: d << "pose " << h.pose_name; break;
    case HoldSegment::Motion::Turn:
      d << "turn " << "xyz"[h.turn_axis] << " " << std::showpos << h.turn_rad * 180.0 / M_PI << std::noshowpos << " deg";
      break;
  }
  if (h.height_m) d << ", height " << *h.height_m << " m";
  if (h.motion != HoldSegment::Motion::Still || h.height_m) d << " over " << h.move_s << " s";
  return d.str();
}

}  // namespace darwin::sim::ode
