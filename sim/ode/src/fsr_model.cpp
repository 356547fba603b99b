#include "darwin/sim/ode/fsr_model.hpp"

#include <algorithm>

namespace darwin::sim::ode {

FsrModel::FsrModel(const Eigen::Vector2d& sole_size_m, double inset_m, double loaded_threshold_n,
                   const Eigen::Vector3d& ground_normal)
    : half_length_(0.5 * sole_size_m.x() - inset_m),
      half_width_(0.5 * sole_size_m.y() - inset_m),
      loaded_threshold_(loaded_threshold_n),
      ground_normal_(ground_normal) {}

void FsrModel::begin_step(const Eigen::Isometry3d& sole_bottom_world) {
  sole_ = sole_bottom_world;
  world_to_sole_ = sole_bottom_world.inverse();
  sensors_ = FootSensors{};
  truth_.clear();
}

void FsrModel::add_contact(const Eigen::Vector3d& point, const Eigen::Vector3d& F) {
  truth_.add(std::max(0.0, F.dot(ground_normal_)), point);
  const double ns = std::max(0.0, F.dot(sole_.linear().col(2)));
  const Eigen::Vector3d local = world_to_sole_ * point;
  const double a = half_length_, w = half_width_;
  const double u = std::clamp((local.x() + a) / (2 * a), 0.0, 1.0);  // 0 rear .. 1 front
  const double v = std::clamp((local.y() + w) / (2 * w), 0.0, 1.0);  // 0 right .. 1 left
  sensors_.fsr_newton[0] += ns * u * v;              // front, left edge
  sensors_.fsr_newton[1] += ns * u * (1 - v);        // front, right edge
  sensors_.fsr_newton[2] += ns * (1 - u) * (1 - v);  // rear, right edge
  sensors_.fsr_newton[3] += ns * (1 - u) * v;        // rear, left edge
}

void FsrModel::end_step() {
  auto& c = sensors_.fsr_newton;
  const double total = c[0] + c[1] + c[2] + c[3];
  sensors_.loaded = total > loaded_threshold_;
  if (total > 1e-9) {
    sensors_.cop_x_m = half_length_ * (c[0] + c[1] - c[2] - c[3]) / total;
    sensors_.cop_y_m = half_width_ * (c[0] - c[1] - c[2] + c[3]) / total;
  }
}

}  // namespace darwin::sim::ode
