#include "darwin/controller/capture_point.hpp"

#include <cmath>

namespace darwin::controller {

double lipm_omega(double com_height, double gravity) {
  return com_height > 0 && gravity > 0 ? std::sqrt(gravity / com_height) : 0.0;
}

Eigen::Vector2d capture_point(const Eigen::Vector2d& com, const Eigen::Vector2d& com_velocity, double omega) {
  return omega > 0 ? Eigen::Vector2d(com + com_velocity / omega) : com;
}

Eigen::Vector2d predicted_capture_point(const Eigen::Vector2d& capture, const Eigen::Vector2d& zmp, double omega, double dt) {
  return zmp + (capture - zmp) * std::exp(omega * dt);
}

Eigen::Vector2d zmp_to_reach(const Eigen::Vector2d& capture, const Eigen::Vector2d& target, double omega, double dt) {
  // target = p + (capture - p) e  =>  p = (target - capture e) / (1 - e), e = e^(omega dt) > 1.
  const double e = std::exp(omega * dt);
  return (target - capture * e) / (1.0 - e);
}

}  // namespace darwin::controller
