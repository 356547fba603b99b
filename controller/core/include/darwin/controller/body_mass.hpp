#pragma once
// The DARwIn-OP's mass distribution, link by link: the torso and the 20 links its servos move, with
// the masses and centres of mass of darwin-op-model.md §5.1 (Webots data; torso COM: the Webots value,
// UNCONFIRMED, §5.3) and the joint anchors and axes of §5.2, all in the torso frame at the zero pose
// (every servo at 2048). body_com() moves each link by the rotations of the joints above it (product of
// exponentials) and returns the whole-body COM in the torso frame.
//
// Used where a lumped model is not enough: the arms held in walkready (shoulders ~45 deg back) put the
// whole-body COM 6 mm behind the zero-arm pose's, and the hip-roll and ankle-pitch links (two MX-28s
// each, 18 mm behind their axes) another 4 mm behind the lumped leg model's.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace darwin::controller {

inline constexpr int kBodyServos = 20;
// Servo angles (servo convention, rad: positive = right-hand rotation about the §5.2 axis), index = ID - 1.
using ServoAngles = std::array<double, kBodyServos>;

struct BodyLink {
  int parent = -1;                                 // index of the link it hangs from; -1 = torso
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // joint point at the zero pose, torso frame (m)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // joint axis at the zero pose, unit
  double mass = 0;                                 // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();   // at the zero pose, torso frame (m)
};

struct BodyMassModel {
  double torso_mass = 0.975599;
  Eigen::Vector3d torso_com{-0.05, 0.0, -0.08};  // Webots; the ROBOTIS CAD value is (-0.0193, 0, -0.0387)
  // links[i] is moved by servo ID i + 1; a parent always comes before its children.
  std::array<BodyLink, kBodyServos> links;

  BodyMassModel();  // the darwin-op-model.md data
  double total_mass() const;
};

// The whole body's servo angles: the arms and head (IDs 1-6, 19, 20) from `upper_body`, the legs
// (IDs 7-18, servo convention) from `leg_servo_angles`.
ServoAngles with_legs(const ServoAngles& upper_body, const std::array<double, 12>& leg_servo_angles);

// Each body's COM at the given servo angles, in the torso frame or, given the torso's pose, in the
// world: [0] the torso, [i] the link servo ID i moves; body_point_mass(model, i) is its mass.
using BodyMassPoints = std::array<Eigen::Vector3d, kBodyServos + 1>;
BodyMassPoints body_mass_points(const BodyMassModel& model, const ServoAngles& servo_angles);
BodyMassPoints body_mass_points(const BodyMassModel& model, const ServoAngles& servo_angles, const Eigen::Isometry3d& torso);
inline double body_point_mass(const BodyMassModel& model, std::size_t i) {
  return i == 0 ? model.torso_mass : model.links[i - 1].mass;
}

// Whole-body COM in the torso frame at the given servo angles.
Eigen::Vector3d body_com(const BodyMassModel& model, const ServoAngles& servo_angles);

// The multibody ZMP of a motion on the ground plane z = ground_z, from the mass points (world frame)
// of three poses `period` apart, at the middle one: each body's acceleration by the central second
// difference, p = sum m_i ((zdd_i + g) x_i - xdd_i (z_i - ground_z)) / sum m_i (zdd_i + g). The
// bodies' own rotational inertia is left out (the model has none). With every body accelerating
// alike this is the cart-table ZMP of the COM; at rest, the COM's ground projection. NaN when nothing
// presses on the ground (sum m_i (zdd_i + g) <= 0: falling).
Eigen::Vector2d multibody_zmp(const BodyMassModel& model, const BodyMassPoints& before, const BodyMassPoints& now,
                              const BodyMassPoints& after, double period, double gravity = 9.81, double ground_z = 0.0);

}  // namespace darwin::controller
