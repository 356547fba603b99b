#include "darwin/sim/ode/imu_model.hpp"

#include <cmath>

namespace darwin::sim::ode {

ImuModel::ImuModel(const ImuParams& params, const Eigen::Matrix3d& accel_in_trunk, const Eigen::Matrix3d& gyro_in_trunk,
                   double gravity_mps2, double step_s, std::uint64_t seed)
    : p_(params),
      accel_in_trunk_(accel_in_trunk),
      gyro_in_trunk_(gyro_in_trunk),
      gravity_(gravity_mps2),
      h_(step_s),
      accel_alpha_(lowpass_alpha(params.accel_lowpass_hz, step_s)),
      gyro_alpha_(lowpass_alpha(params.gyro_lowpass_hz, step_s)),
      rng_(seed) {}

double ImuModel::lowpass_alpha(double fc, double h) { return fc > 0.0 ? 1.0 - std::exp(-2.0 * M_PI * fc * h) : 1.0; }

void ImuModel::reset_at_rest(const Eigen::Matrix3d& trunk_rotation) {
  const Eigen::Matrix3d Ra = trunk_rotation * accel_in_trunk_;
  accel_filtered_ = Ra.transpose() * Eigen::Vector3d(0, 0, gravity_);
  gyro_filtered_.setZero();
  prev_point_velocity_.setZero();
  state_.specific_force_mps2 = {accel_filtered_.x(), accel_filtered_.y(), accel_filtered_.z()};
  state_.angular_rate_rad_s = {};
}

const ImuState& ImuModel::update(const Eigen::Vector3d& vel, const Eigen::Matrix3d& trunk_rotation,
                                 const Eigen::Vector3d& angular_velocity_world) {
  const Eigen::Vector3d a = (vel - prev_point_velocity_) / h_;
  prev_point_velocity_ = vel;
  const Eigen::Matrix3d Ra = trunk_rotation * accel_in_trunk_;
  const Eigen::Matrix3d Rg = trunk_rotation * gyro_in_trunk_;
  const Eigen::Vector3d f = Ra.transpose() * (a + Eigen::Vector3d(0, 0, gravity_));
  const Eigen::Vector3d w = Rg.transpose() * angular_velocity_world;
  accel_filtered_ += accel_alpha_ * (f - accel_filtered_);
  gyro_filtered_ += gyro_alpha_ * (w - gyro_filtered_);
  Eigen::Vector3d fa = accel_filtered_ + p_.accel_bias_mps2;
  Eigen::Vector3d wg = gyro_filtered_ + p_.gyro_bias_rad_s;
  // Draw order (accel, gyro per axis) is part of a seeded run's identity: keep it.
  for (int i = 0; i < 3; ++i) {
    if (p_.accel_noise_std_mps2 > 0.0) fa[i] += p_.accel_noise_std_mps2 * normal_(rng_);
    if (p_.gyro_noise_std_rad_s > 0.0) wg[i] += p_.gyro_noise_std_rad_s * normal_(rng_);
  }
  state_.specific_force_mps2 = {fa.x(), fa.y(), fa.z()};
  state_.angular_rate_rad_s = {wg.x(), wg.y(), wg.z()};
  return state_;
}

}  // namespace darwin::sim::ode
