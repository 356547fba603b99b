#pragma once
// The scenario's `held` segments as a trunk trajectory (internal, no ODE): which segment acts at a
// time, and where the trunk link frame is then. The plant (ode_plant.cpp) makes the trunk an ODE
// kinematic body while a segment acts and drives it along this trajectory, one step at a time.
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "darwin/sim/ode/scenario.hpp"

namespace darwin::sim::ode {

// Progress 0 -> 1 over `move_s` seconds: the rate ramps up as a raised cosine over `ramp_s`, stays
// constant, and ramps down the same way, so position, rate and acceleration are continuous (no jerk
// spike into the gyro low-pass, and the peak rate is only 1 / (move - ramp), not the 2 / move of a
// pure raised cosine). tau is clamped to [0, move_s].
struct Progress {
  double s = 0.0;     // 0..1
  double rate = 0.0;  // ds/dt, 1/s
};
Progress smooth_progress(double tau, double move_s, double ramp_s);

class HeldTrunk {
 public:
  HeldTrunk() = default;
  explicit HeldTrunk(std::vector<HoldSegment> segments) : segments_(std::move(segments)) {}

  bool empty() const { return segments_.empty(); }
  // The segment acting at t ([start, start + duration), with the event slack of scenario_events), or -1.
  int segment_at(double t) const;
  const HoldSegment& segment(int k) const { return segments_[k]; }

  // Starts segment k from the trunk link pose `from` (world frame).
  void begin(int k, const Eigen::Isometry3d& from);
  void release() { current_ = -1; }
  int current() const { return current_; }  // -1: not held

  // The current segment's trunk link pose at time t (before its start: the start pose; after its
  // move: the end pose).
  Eigen::Isometry3d pose_at(double t) const;
  // Where the current segment leaves the trunk (at rest).
  Eigen::Isometry3d end_pose() const { return pose_at(1e300); }

  // One line for the plant's event list, e.g. "held[1]: turn z +360 deg over 5 s".
  std::string describe(int k) const;

 private:
  std::vector<HoldSegment> segments_;
  int current_ = -1;
  Eigen::Isometry3d from_ = Eigen::Isometry3d::Identity();
  Eigen::AngleAxisd world_rotation_{0.0, Eigen::Vector3d::UnitZ()};  // Pose: from -> target, world frame
  Eigen::Vector3d target_position_ = Eigen::Vector3d::Zero();
};

}  // namespace darwin::sim::ode
