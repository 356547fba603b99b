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
#include "darwin/controller/state_estimator.hpp"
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

// One foot's centre of pressure in its sole frame and total force, from its four cells (invalid when the
// board did not answer or reads no load).
inline FootPressure foot_pressure(const io::FootReading& r, const std::array<std::array<double, 2>, 4>& cells) {
  FootPressure p;
  if (!r.valid) return p;
  double fx = 0, fy = 0, total = 0;
  for (int k = 0; k < 4; ++k) {
    fx += r.fsr_newton[k] * cells[k][0], fy += r.fsr_newton[k] * cells[k][1];
    total += r.fsr_newton[k];
  }
  if (!(total > 0)) return p;
  p.valid = true, p.force = total, p.cop = {fx / total, fy / total};
  return p;
}

// World ZMP from the FSR readings and the planned feet: each foot's CoP placed with its planned pose,
// the two combined by force. nullopt when the boards are absent, did not answer this period, or carry
// too little load.
inline std::optional<PlanarPoint> fsr_zmp(const io::RobotState& s, const FootState& left, const FootState& right,
                                          const FsrLayout& layout) {
  if (!s.left_foot.valid || !s.right_foot.valid) return std::nullopt;
  double fx = 0, fy = 0, total = 0;
  auto add_foot = [&](const FootPressure& p, const FootState& foot) {
    if (!p.valid) return;
    const double c = std::cos(foot.yaw), sn = std::sin(foot.yaw);
    fx += p.force * (foot.position.x() + c * p.cop.x() - sn * p.cop.y());
    fy += p.force * (foot.position.y() + sn * p.cop.x() + c * p.cop.y());
    total += p.force;
  };
  add_foot(foot_pressure(s.left_foot, layout.left_cells), left);
  add_foot(foot_pressure(s.right_foot, layout.right_cells), right);
  if (total < layout.min_total_newton) return std::nullopt;
  return PlanarPoint{fx / total, fy / total};
}

}  // namespace darwin::controller::app
