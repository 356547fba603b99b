#pragma once
// Scenario files (YAML): how a run starts and what happens to the robot during it. Example
// (assets/scenarios/push-sideways.yaml):
//
//   name: push-sideways
//   end_time: 5.0                      # s
//   start_pose:
//     counts: [1498, 2518, ...]        # 20 servo values, IDs 1..20 (e.g. page 9 "walkready")
//     servo_power: true                # CM730 DXL power at t = 0
//     torque_on: true                  # servos hold the start pose at t = 0
//   model: {torso_com: webots}         # optional, a torso_com variant of assets/darwin-op-variants.yaml
//   ground: {slope_deg: 0.0, slope_axis: [0, 1, 0]}   # plane tilted about a world axis through the origin
//   extra_trunk_mass: {mass: 0.2, position: [-0.05, 0, -0.05]}   # kg; trunk frame, m
//   pushes:                            # force in the WORLD frame (N), point in the TRUNK frame (m)
//     - {time: 1.5, duration: 0.1, force: [0, 10, 0], point: [-0.03, 0, -0.06]}
//   buttons:                           # CM730 BUTTON bits held for a while: mode (bit 0), start (bit 1)
//     - {time: 0.5, duration: 0.2, button: start}
//
// Every key is optional except none; unknown keys are errors. Errors name the file, line, column and key.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "darwin/sim/plant.hpp"

namespace darwin::sim::ode {

struct Push {
  double start_s = 0.0;
  double duration_s = 0.0;
  Eigen::Vector3d force_world_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_trunk_m = Eigen::Vector3d::Zero();  // trunk link frame (origin on the shoulder line)
};

struct ButtonPress {
  double start_s = 0.0;
  double duration_s = 0.1;
  std::uint8_t bits = 0;  // bit0 MODE, bit1 START
};

struct Scenario {
  std::string name = "default";
  std::string source;  // file it came from, if any
  double end_time_s = 10.0;
  std::array<int, kServoCount> start_counts{};  // servo values; default 2048 everywhere (zero pose)
  bool servo_power = true;
  bool torque_on = true;
  std::string torso_com_variant;  // empty = as in the URDF
  double slope_rad = 0.0;
  Eigen::Vector3d slope_axis = Eigen::Vector3d::UnitY();
  double extra_trunk_mass_kg = 0.0;
  Eigen::Vector3d extra_trunk_mass_position_m = Eigen::Vector3d::Zero();
  std::vector<Push> pushes;
  std::vector<ButtonPress> buttons;

  Scenario() { start_counts.fill(2048); }
};

// Servo value <-> servo angle (MX-28 4096-step mode: 2048 = 0, 2*pi/4096 rad per count).
inline double counts_to_rad(int counts) { return (counts - 2048) * (2.0 * 3.14159265358979323846 / 4096.0); }

std::optional<Scenario> load_scenario(const std::string& path, std::string* error);
std::optional<Scenario> parse_scenario(const std::string& yaml_text, const std::string& source_name,
                                       std::string* error);

}  // namespace darwin::sim::ode
