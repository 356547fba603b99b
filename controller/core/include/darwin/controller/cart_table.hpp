#pragma once
// Cart-table model of one horizontal axis (paper eq. 8-10, Kajita 2003): state [x, xdot, xddot],
// input = COM jerk held constant over one period T, output = ZMP p = x - (z_c / g) xddot.
#include <Eigen/Dense>

#include "darwin/controller/result.hpp"

namespace darwin::controller {

struct CartTableParams {
  // COM height z_c. 0.20 m is the whole-body COM of the darwin-op-model.md (Webots) mass data in
  // the default walking crouch, hip 0.20 m above the sole, knee ~52 deg (see core/README.md).
  double com_height = 0.20;
  double period = 0.01;   // control period T (paper: 100 Hz)
  double gravity = 9.81;
};

struct CartTableModel {
  CartTableParams params;
  Eigen::Matrix3d A;
  Eigen::Vector3d B;
  Eigen::RowVector3d C;

  // Rejects z_c <= 0, T <= 0, g <= 0 and non-finite values.
  static Result<CartTableModel> create(const CartTableParams& params);

  double zmp(const Eigen::Vector3d& x) const { return C * x; }
  Eigen::Vector3d step(const Eigen::Vector3d& x, double jerk) const { return A * x + B * jerk; }
};

// Shared validation, also used by other factories; empty string when valid.
std::string validate(const CartTableParams& params);

}  // namespace darwin::controller
