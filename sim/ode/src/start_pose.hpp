#pragma once
// Where the robot starts, as kinematics on the model alone (no ODE): the start pose of a scenario
// placed on the ground, and the geometry of the soles that placing, settling and the FSR share.
#include <Eigen/Geometry>

#include <array>
#include <vector>

#include "darwin/sim/ode/model.hpp"

namespace darwin::sim::ode {

// The sole frame of foot f (index by Foot): bottom centre of the sole box, its axes, in the world,
// from the foot link's world pose.
Eigen::Isometry3d sole_bottom_pose(const RobotModel& model, const Eigen::Isometry3d& foot_link_pose, int foot);

// Lowest signed distance of any collision shape to the ground plane through the origin.
double lowest_point(const RobotModel& model, const std::vector<Eigen::Isometry3d>& link_poses,
                    const Eigen::Vector3d& ground_normal);

// Joint angles (one per model joint) of the servo counts; passive joints 0.
std::vector<double> start_joint_angles(const RobotModel& model, const std::array<int, kServoCount>& counts);

// World pose of every link for the start pose: feet level (on average), the sole centres' midpoint
// over the origin, the lowest point on the ground, then raised by lift_m (a hung robot).
std::vector<Eigen::Isometry3d> start_link_poses(const RobotModel& model, const std::array<int, kServoCount>& counts,
                                                const Eigen::Vector3d& ground_normal, double lift_m);

}  // namespace darwin::sim::ode
