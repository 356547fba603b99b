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
//   held:                              # the trunk in a person's hands (HoldSegment below)
//     - {time: 0, duration: 3, move: 1.5, pose: upright, height: 0.55}
//     - {time: 3, duration: 6, move: 5, turn: {axis: z, angle_deg: 360}}
//
// Every key is optional except none; unknown keys are errors. Errors name the file, line, column and key.
#include <Eigen/Core>
#include <Eigen/Geometry>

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

// The trunk held in a person's hands for [start, start + duration): it is moved kinematically (it
// follows the trajectory exactly, nothing the limbs or the ground do moves it; ode_world.hpp says
// why a kinematic body) from where it is at the segment's start. For the first `move_s` seconds it
// moves, then it holds still until the segment ends. The motion's rate ramps up and down smoothly
// (raised cosine over `ramp` seconds at each end, default min(0.5 s, move/4), constant in between;
// ramp = move/2 is a pure raised cosine: smooth_progress() in sim/ode/src/held_trunk.hpp), so a turn
// of A degrees peaks at A / (move - ramp) deg/s. Segments
// that follow each other without a gap hand the trunk on at rest; after a segment with no
// successor the trunk is released (dynamic again, it falls).
struct HoldSegment {
  enum class Motion { Still, Pose, Turn };
  double start_s = 0.0;
  double duration_s = 0.0;
  double move_s = 0.0;  // = duration_s unless the scenario gives `move`
  double ramp_s = 0.0;  // rate ramp at each end of the move: `ramp`, default hold_default_ramp_s(move_s)
  Motion motion = Motion::Still;
  std::string pose_name;  // Pose: the named pose or "rpy_deg [r, p, y]"
  // Pose: the trunk's orientation in the world at the end of the move (slerp from the start).
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  int turn_axis = 2;       // Turn: about the trunk's own x (0), y (1) or z (2) axis, as it was at the start
  double turn_rad = 0.0;   // Turn: signed, right-handed about that axis
  std::optional<double> height_m;  // trunk origin above world z = 0 at the end of the move (default: kept)
};

inline double hold_default_ramp_s(double move_s) { return move_s < 2.0 ? 0.25 * move_s : 0.5; }

// Named trunk orientations of `held[].pose` (world frame; yaw 0 = the initial heading):
// upright, upside_down, on_back (front up: trunk x up), on_front (x down), on_left_side (left side
// down: trunk y down), on_right_side (y up). nullopt for another name.
std::optional<Eigen::Quaterniond> named_hold_pose(const std::string& name);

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
  std::vector<HoldSegment> held;  // in time order, not overlapping

  Scenario() { start_counts.fill(2048); }
};

// Servo value <-> servo angle (MX-28 4096-step mode: 2048 = 0, 2*pi/4096 rad per count).
inline double counts_to_rad(int counts) { return (counts - 2048) * (2.0 * 3.14159265358979323846 / 4096.0); }

std::optional<Scenario> load_scenario(const std::string& path, std::string* error);
std::optional<Scenario> parse_scenario(const std::string& yaml_text, const std::string& source_name,
                                       std::string* error);

}  // namespace darwin::sim::ode
