#pragma once
// What the controller believes about its trunk, from the CM730 IMU alone: roll and pitch from a
// complementary filter (gyro integrated, pulled towards the accelerometer's gravity direction), and
// the measured ZMP of the cart-table model, p = c - (z_c / g) * a, where a is the trunk's horizontal
// acceleration (specific force rotated to the world, gravity removed) and c the planned COM.
#include <cmath>

#include "darwin/protocols/units.hpp"

namespace darwin::controller::app {

class TrunkEstimator {
 public:
  TrunkEstimator(double period_s, double time_constant_s) : alpha_(time_constant_s / (time_constant_s + period_s)), dt_(period_s) {}

  void update(const protocols::BodyVector& f, const protocols::BodyVector& w) {
    const double roll_acc = std::atan2(f.y, f.z);
    const double pitch_acc = std::atan2(-f.x, std::hypot(f.y, f.z));
    if (!initialised_) {
      roll_ = roll_acc, pitch_ = pitch_acc, initialised_ = true;
    } else {
      roll_ = alpha_ * (roll_ + w.x * dt_) + (1 - alpha_) * roll_acc;
      pitch_ = alpha_ * (pitch_ + w.y * dt_) + (1 - alpha_) * pitch_acc;
    }
    // Specific force in a yaw-aligned world frame: R = Ry(pitch) * Rx(roll) applied to the body vector.
    const double cr = std::cos(roll_), sr = std::sin(roll_), cp = std::cos(pitch_), sp = std::sin(pitch_);
    const double y1 = cr * f.y - sr * f.z, z1 = sr * f.y + cr * f.z;
    ax_ = cp * f.x + sp * z1;
    ay_ = y1;
  }
  double roll() const { return roll_; }
  double pitch() const { return pitch_; }
  double tilt() const { return std::acos(std::clamp(std::cos(roll_) * std::cos(pitch_), -1.0, 1.0)); }
  // Horizontal trunk acceleration in the trunk's heading frame (m/s^2).
  double accel_forward() const { return ax_; }
  double accel_left() const { return ay_; }
  bool initialised() const { return initialised_; }

 private:
  double alpha_, dt_;
  bool initialised_ = false;
  double roll_ = 0, pitch_ = 0, ax_ = 0, ay_ = 0;
};

}  // namespace darwin::controller::app
