#pragma once
// Swing foot trajectory (paper 2.3). Single support is split into initial (alpha T_ss),
// medial and terminal (alpha T_ss) parts: the foot rises to Z_g in the initial part, stays at Z_g
// in the medial part and comes down in the terminal part (quintic blends, so height, vertical
// velocity and acceleration are continuous and zero at lift-off; at touch-down the acceleration is
// zero and the downward speed is landing_speed). The horizontal pose moves from C_i to C_i + S_i
// (eq. 7) with one quintic over the whole single support, so it starts and ends at rest. In double
// support the foot stays flat on the ground.
//
// Why a landing speed: a descent that ends at rest is ~(t_ss - t)^3 near the ground (0.2 mm 20 ms
// before touch-down for Z_g 0.02 m over 0.2 s), so a foot a millimetre low or tilted lands tens of
// milliseconds early. Crossing the ground at v makes a height error e cost only e / v (ROBOTIS' sine
// swing lands at pi Z_g / T_ss).
#include <Eigen/Core>
#include <string>

#include "darwin/controller/types.hpp"

namespace darwin::controller {

struct SwingParams {
  double lift_height = 0.03;  // Z_g (ROBOTIS uses 0.04; 0.03 keeps knee margin in the crouch)
  double alpha = 0.25;        // initial and terminal fraction of T_ss, 0 < alpha <= 0.5
  double landing_speed = 0.0; // downward foot speed at touch-down (m/s), >= 0
};
std::string validate(const SwingParams& p);
// The descent with landing speed v stays monotonic (never rises, never dips below the ground) while
// v <= 2.5 Z_g / (alpha T_ss); empty when `p` satisfies that for single support `t_ss`.
std::string validate_descent(const SwingParams& p, double t_ss);

struct FootState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // sole frame origin, world
  double yaw = 0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw_rate = 0;
};

// Foot on the ground at a planar pose, at rest.
FootState grounded(const Pose2D& p);

// Swing foot at time t in [0, t_ss] after lift-off (clamped outside).
FootState swing_foot(const Pose2D& from, const Pose2D& to, double t, double t_ss,
                     const SwingParams& p);

}  // namespace darwin::controller
