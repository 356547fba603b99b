#pragma once
// The FSR foot boards as plain arithmetic, no ODE. Per physics step, one foot's ground contacts
// (point and force on the foot, world frame) are summed twice:
//  * FSR cells: the force along the sole normal, shared by four cells at the sole corners (inset
//    from them) with bilinear weights — a plate on four load cells, which keeps the total and the
//    centre of pressure. Cell order [0] front-left, [1] front-right, [2] rear-right, [3] rear-left;
//    the CoP in the sole frame (x forward, y left, origin at the sole's bottom centre).
//  * ground truth: the force along the ground normal and its centre of pressure in the world.
#include <Eigen/Geometry>

#include "darwin/sim/plant.hpp"

namespace darwin::sim::ode {

// Centre of pressure of normal forces at points, summed over one step (world frame).
class PressureCentre {
 public:
  void clear() {
    force_ = 0.0;
    moment_.setZero();
  }
  void add(double normal_force_n, const Eigen::Vector3d& point) {
    force_ += normal_force_n;
    moment_ += normal_force_n * point;
  }
  double force_n() const { return force_; }
  bool valid() const { return force_ > 1e-9; }  // loaded at all
  Eigen::Vector2d xy() const { return (moment_ / force_).head<2>(); }  // only if valid()

 private:
  double force_ = 0.0;
  Eigen::Vector3d moment_ = Eigen::Vector3d::Zero();  // sum of force * point
};

class FsrModel {
 public:
  // sole_size_m: length (x) and width (y) of the sole box; the cells sit inset_m in from its
  // corners. FootSensors::loaded above loaded_threshold_n in total.
  FsrModel(const Eigen::Vector2d& sole_size_m, double inset_m, double loaded_threshold_n,
           const Eigen::Vector3d& ground_normal = Eigen::Vector3d::UnitZ());

  // Starts a step: clears the sums. sole_bottom_world: the sole frame (bottom centre) in the world.
  void begin_step(const Eigen::Isometry3d& sole_bottom_world);
  // One contact of this foot: point and contact force on the foot, world frame. Only pushing
  // (positive normal) components count; a point outside the cell rectangle loads the nearest edge.
  void add_contact(const Eigen::Vector3d& point_world, const Eigen::Vector3d& force_world);
  // Ends the step: the loaded flag and the FSR CoP.
  void end_step();

  const FootSensors& sensors() const { return sensors_; }
  const PressureCentre& ground_truth() const { return truth_; }
  double cell_half_length_m() const { return half_length_; }  // cells at x = +-this
  double cell_half_width_m() const { return half_width_; }    // and y = +-this

 private:
  double half_length_, half_width_;
  double loaded_threshold_;
  Eigen::Vector3d ground_normal_;
  Eigen::Isometry3d sole_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_to_sole_ = Eigen::Isometry3d::Identity();
  FootSensors sensors_{};
  PressureCentre truth_;
};

}  // namespace darwin::sim::ode
