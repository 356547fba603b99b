#pragma once
// The trunk IMU of the CM730 (LIS331DLH accelerometer, L3G4200D gyro) as plain arithmetic, no ODE.
// Once per physics step the plant hands it the accelerometer point's world velocity, the trunk's
// orientation and its world angular velocity. The model finite-differences the velocity, adds
// gravity (an accelerometer reads specific force: +g on z when upright and still), turns both into
// the sensor frames, low-passes them (first order), then adds biases and white Gaussian noise from
// its own seeded generator. The CM730 axis mapping and 10-bit counts are the bus side's.
#include <Eigen/Geometry>

#include <cstdint>
#include <random>

#include "darwin/sim/plant.hpp"

namespace darwin::sim::ode {

struct ImuParams {
  // Noise is white, Gaussian, per reading (one reading per physics step), after the low-pass.
  double accel_noise_std_mps2 = 0.02;   // LIS331DLH 218 ug/rtHz over ~50 Hz = 0.015 m/s^2
  double gyro_noise_std_rad_s = 0.004;  // L3G4200D 0.03 dps/rtHz over ~50 Hz = 0.0037 rad/s
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  double accel_lowpass_hz = 50.0;  // first-order; 0 = none (sensor bandwidth; the CM730 samples at 260 Hz)
  double gyro_lowpass_hz = 50.0;
};

class ImuModel {
 public:
  // accel_in_trunk, gyro_in_trunk: the sensor frames' orientation in the trunk link frame (URDF
  // frames `accelerometer`, `gyro`). One update() per step of step_s seconds.
  ImuModel(const ImuParams& params, const Eigen::Matrix3d& accel_in_trunk, const Eigen::Matrix3d& gyro_in_trunk,
           double gravity_mps2, double step_s, std::uint64_t seed);

  // A sensor at rest in this trunk orientation: the filters start settled on gravity and zero rate
  // (so a standing robot does not read a 0 -> g step at start-up); the reading has no bias or noise.
  void reset_at_rest(const Eigen::Matrix3d& trunk_rotation);

  // One physics step later. accel_point_velocity_world: world velocity of the accelerometer point;
  // angular_velocity_world: the trunk's. Draws six normal variates per call (accel x, gyro x,
  // accel y, ...; none for a noise sigma of 0).
  const ImuState& update(const Eigen::Vector3d& accel_point_velocity_world, const Eigen::Matrix3d& trunk_rotation,
                         const Eigen::Vector3d& angular_velocity_world);

  const ImuState& state() const { return state_; }
  // Low-pass outputs before bias and noise (body frames).
  const Eigen::Vector3d& filtered_specific_force() const { return accel_filtered_; }
  const Eigen::Vector3d& filtered_angular_rate() const { return gyro_filtered_; }

  // Weight of a new sample in the first-order low-pass y += alpha * (x - y) at step h: the exact
  // discretisation of a cutoff of fc Hz; 1 (no filter) for fc = 0.
  static double lowpass_alpha(double cutoff_hz, double step_s);

 private:
  ImuParams p_;
  Eigen::Matrix3d accel_in_trunk_, gyro_in_trunk_;
  double gravity_;
  double h_;
  double accel_alpha_, gyro_alpha_;
  Eigen::Vector3d accel_filtered_ = Eigen::Vector3d::Zero(), gyro_filtered_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_point_velocity_ = Eigen::Vector3d::Zero();
  ImuState state_{};
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace darwin::sim::ode
