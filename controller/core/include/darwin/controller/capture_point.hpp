#pragma once
// Capture point (Pratt et al. 2006) = divergent component of motion (Englsberger et al. 2015) of the
// linear inverted pendulum: xi = c + c_dot / omega, omega = sqrt(g / z_c). With the ZMP held at p,
// xi moves away from p exponentially, xi(t) = p + (xi(0) - p) e^(omega t), while the convergent part
// decays; so the COM comes to rest over p exactly when xi = p, and a robot whose xi leaves the
// support polygon must step towards it. Plain functions over 2-D walk-frame points; no state.
#include <Eigen/Core>

namespace darwin::controller {

// omega = sqrt(g / z_c); 0 if either is not positive.
double lipm_omega(double com_height, double gravity = 9.81);

// The instantaneous capture point of a COM at `com` moving at `com_velocity` (walk frame).
Eigen::Vector2d capture_point(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity, double omega);

// The capture point `dt` seconds later with the ZMP held at `zmp`.
Eigen::Vector2d predicted_capture_point(const Eigen::Vector2d& capture, const Eigen::Vector2d& zmp, double omega, double dt);

// The constant ZMP that brings the capture point from `capture` to `target` in `dt` (> 0): what the
// feet would have to provide; outside the support polygon it is the case for a step.
Eigen::Vector2d zmp_to_reach(const Eigen::Vector2d& capture, const Eigen::Vector2d& target, double omega, double dt);

}  // namespace darwin::controller
