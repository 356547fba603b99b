#include "darwin/controller/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::controller {
namespace {

// Quintic 0 -> 1 with zero first and second derivative at both ends; returns s and ds/dtau.
void quintic(double tau, double& s, double& ds) {
  tau = std::clamp(tau, 0.0, 1.0);
  const double t2 = tau * tau, t3 = t2 * tau;
  s = t3 * (10 - 15 * tau + 6 * t2);
  ds = 30 * t2 * (1 - 2 * tau + t2);
}

}  // namespace

std::string validate(const SwingParams& p) {
  if (!std::isfinite(p.lift_height) || p.lift_height < 0 || p.lift_height > 0.1)
    return "swing: lift_height Z_g must be within [0, 0.1] m";
  if (!std::isfinite(p.alpha) || p.alpha <= 0 || p.alpha > 0.5)
    return "swing: alpha must be in (0, 0.5]";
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
    quintic((t - (t_ss - ta)) / ta, s, ds);
    f.position.z() = std::max(0.0, p.lift_height * (1 - s));
    f.velocity.z() = -p.lift_height * ds / ta;
  } else {
    f.position.z() = p.lift_height;
  }
  return f;
}

}  // namespace darwin::controller
