#include "darwin/controller/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace darwin::controller {
namespace {

// Quintic 0 -> 1 with zero first and second derivative at both ends; returns s and ds/dtau.
void quintic(double tau, double& s, double& ds) {
  tau = std::clamp(tau, 0.0, 1.0);
  const double t2 = tau * tau, t3 = t2 * tau;
  s = t3 * (10 - 15 * tau + 6 * t2);
  ds = 30 * t2 * (1 - 2 * tau + t2);
}

// Quintic with h = h' = h'' = 0 at 0 and h = 0, h' = 1, h'' = 0 at 1: adds an end velocity to a
// quintic blend without changing its end points or its acceleration there.
void end_velocity_quintic(double tau, double& h, double& dh) {
  tau = std::clamp(tau, 0.0, 1.0);
  const double t2 = tau * tau;
  h = t2 * tau * (-4 + 7 * tau - 3 * t2);
  dh = t2 * (-12 + 28 * tau - 15 * t2);
}

// The bound of validate_descent(): min over tau of 30 (1 - tau)^2 / (12 - 28 tau + 15 tau^2), at tau = 0.
constexpr double kMonotoneDescentRatio = 2.5;

}  // namespace

std::string validate(const SwingParams& p) {
  if (!std::isfinite(p.lift_height) || p.lift_height < 0 || p.lift_height > 0.1)
    return "swing: lift_height Z_g must be within [0, 0.1] m";
  if (!std::isfinite(p.alpha) || p.alpha <= 0 || p.alpha > 0.5)
    return "swing: alpha must be in (0, 0.5]";
  if (!std::isfinite(p.landing_speed) || p.landing_speed < 0 || p.landing_speed > 1)
    return "swing: landing_speed must be within [0, 1] m/s";
  return {};
}

std::string validate_descent(const SwingParams& p, double t_ss) {
  if (!(t_ss > 0) || !(p.alpha > 0)) return {};  // the planner and validate() refuse those
  const double limit = kMonotoneDescentRatio * p.lift_height / (p.alpha * t_ss);
  if (p.landing_speed > limit) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "swing: landing_speed %.3f m/s is above 2.5 Z_g / (alpha T_ss) = %.3f m/s (the descent would rise first)",
                  p.landing_speed, limit);
    return buf;
  }
  return {};
}

FootState grounded(const Pose2D& p) {
  FootState f;
  f.position = {p.x, p.y, 0};
  f.yaw = p.yaw;
  return f;
}

FootState swing_foot(const Pose2D& from, const Pose2D& to, double t, double t_ss,
                     const SwingParams& p) {
  if (!(t_ss > 0)) return grounded(t > 0 ? to : from);
  t = std::clamp(t, 0.0, t_ss);
  FootState f;
  double s, ds;
  quintic(t / t_ss, s, ds);
  const double dyaw = wrap_angle(to.yaw - from.yaw);
  f.position.x() = from.x + s * (to.x - from.x);
  f.position.y() = from.y + s * (to.y - from.y);
  f.yaw = wrap_angle(from.yaw + s * dyaw);
  f.velocity.x() = ds / t_ss * (to.x - from.x);
  f.velocity.y() = ds / t_ss * (to.y - from.y);
  f.yaw_rate = ds / t_ss * dyaw;

  const double ta = p.alpha * t_ss;
  if (t < ta) {
    quintic(t / ta, s, ds);
    f.position.z() = p.lift_height * s;
    f.velocity.z() = p.lift_height * ds / ta;
  } else if (t > t_ss - ta) {
    const double tau = (t - (t_ss - ta)) / ta;
    double h, dh;
    quintic(tau, s, ds);
    end_velocity_quintic(tau, h, dh);
    f.position.z() = std::max(0.0, p.lift_height * (1 - s) - p.landing_speed * ta * h);
    f.velocity.z() = -p.lift_height * ds / ta - p.landing_speed * dh;
  } else {
    f.position.z() = p.lift_height;
  }
  return f;
}

}  // namespace darwin::controller
