#pragma once
// Measured ZMP from the FSR feet: each foot's centre of pressure from its four force cells, placed
// with the foot's planned pose, and the two feet combined by force. The cell layout of the real
// boards is UNCONFIRMED (the e-manual's figure is an image; the FSR tutorial suggests the two boards
// are mirror images), so it is configuration: positions of FSR1..4 in each sole frame (origin under
// the ankle axis, x forward, y left).
#include <array>
#include <cmath>
#include <optional>

#include "darwin/controller/io/dxl_robot.hpp"
#include "darwin/controller/swing_trajectory.hpp"

namespace darwin::controller::app {

struct FsrLayout {
  // Sole box 105 x 66 mm, centred 1 mm behind and 11 mm outside the ankle axis (darwin-op-model.md
  // §6.1); cells at its corners in the order front-left, front-right, rear-right, rear-left of each
  // sole (as darwin-sim reports them).
  std::array<std::array<double, 2>, 4> left_cells{{{0.0515, 0.044}, {0.0515, -0.022}, {-0.0535, -0.022}, {-0.0535, 0.044}}};
  std::array<std::array<double, 2>, 4> right_cells{{{0.0515, 0.022}, {0.0515, -0.044}, {-0.0535, -0.044}, {-0.0535, 0.022}}};
  double min_total_newton = 2.0;  // below this the feet are not trusted (robot in the air, sensor off)
};

struct PlanarPoint {
  double x = 0, y = 0;
};

// World ZMP from the FSR readings and the planned feet, or nullopt when the boards are absent, did not
// answer this period, or carry too little load.
inline std::optional<PlanarPoint> fsr_zmp(const io::RobotState& s, const FootState& left, const FootState& right,
                                          const FsrLayout& layout) {
  if (!s.left_foot.valid || !s.right_foot.valid) return std::nullopt;
  double fx = 0, fy = 0, total = 0;
  auto add_foot = [&](const io::FootReading& r, const FootState& foot, const std::array<std::array<double, 2>, 4>& cells) {
    const double c = std::cos(foot.yaw), sn = std::sin(foot.yaw);
    for (int k = 0; k < 4; ++k) {
      const double f = r.fsr_newton[k];
      const double lx = cells[k][0], ly = cells[k][1];
      fx += f * (foot.position.x() + c * lx - sn * ly);
      fy += f * (foot.position.y() + sn * lx + c * ly);
      total += f;
    }
  };
  add_foot(s.left_foot, left, layout.left_cells);
  add_foot(s.right_foot, right, layout.right_cells);
  if (total < layout.min_total_newton) return std::nullopt;
  return PlanarPoint{fx / total, fy / total};
}

}  // namespace darwin::controller::app
