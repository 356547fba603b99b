#pragma once
// The robot description the ODE plant is built from: read from a URDF file (urdfdom) plus a servo map
// (YAML). Nothing the files state is repeated in C++; this is only their in-memory form.
#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "darwin/sim/plant.hpp"

namespace darwin::sim::ode {

struct CollisionShape {
  enum class Type { Box, Sphere, Cylinder };
  Type type = Type::Box;
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // in the link frame
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();      // Box: full edge lengths
  double radius = 0.0;                                     // Sphere, Cylinder
  double length = 0.0;                                     // Cylinder (along its local z)
};

struct LinkModel {
  std::string name;
  int parent_joint = -1;                             // index into RobotModel::joints, -1 for the root
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();     // in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero(); // about the COM, link-frame axes
  std::vector<CollisionShape> shapes;
};

// A revolute joint. Fixed joints of the file are folded into their parent link (mass lumped, frames
// kept in RobotModel::frames).
struct JointModel {
  std::string name;
  int parent_link = -1, child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child (joint) frame in the parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in the joint frame
  double lower = 0.0, upper = 0.0;                           // rad
  double effort = 0.0, velocity = 0.0;                       // from <limit>, informational
};

// A named frame rigidly attached to a link (a massless URDF link on a fixed joint, e.g. the IMU).
struct FixedFrame {
  std::string name;
  int link = -1;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // in the link frame
};

struct ServoMapEntry {
  int id = 0;                 // 1..20
  std::string name;           // ROBOTIS JointData name
  std::string joint;          // URDF joint name
  int joint_index = -1;       // into RobotModel::joints
  double sign = 1.0;          // joint angle = sign * (servo angle - offset_rad)
  double offset_rad = 0.0;
};

struct RobotModel {
  std::vector<LinkModel> links;    // links[0] is the root; parents come before children
  std::vector<JointModel> joints;  // joints[i].child_link > joints[i].parent_link
  std::vector<FixedFrame> frames;
  std::array<ServoMapEntry, kServoCount> servos{};  // index = ID - 1
  int trunk_link = -1;
  std::array<int, 2> foot_link{-1, -1};    // index by Foot
  std::array<int, 2> sole_shape{-1, -1};   // index into links[foot_link].shapes
  int accelerometer_frame = -1, gyro_frame = -1;  // into frames

  int link_index(const std::string& name) const;
  int joint_index(const std::string& name) const;
  int frame_index(const std::string& name) const;
  double total_mass() const;

  // World pose of every link frame for a trunk pose and joint angles (one per joint, rad).
  std::vector<Eigen::Isometry3d> forward_kinematics(const Eigen::Isometry3d& root_pose,
                                                    const std::vector<double>& joint_angles) const;
  // Whole-body centre of mass (world) for the given link poses.
  Eigen::Vector3d center_of_mass(const std::vector<Eigen::Isometry3d>& link_poses) const;

  // Servo angle <-> joint angle through the servo map.
  double joint_from_servo(int servo_index, double servo_angle_rad) const;
  double servo_from_joint(int servo_index, double joint_angle_rad) const;
};

// Loads the URDF and the servo map. On failure returns nullopt and says why (file, key, line).
std::optional<RobotModel> load_robot_model(const std::string& urdf_path, const std::string& servo_map_path,
                                           std::string* error);

// Replaces the trunk COM by the named entry of the `torso_com:` map in a variants file
// (assets/darwin-op-variants.yaml). The mass and tensor about the COM are kept.
bool apply_torso_com_variant(RobotModel& model, const std::string& variants_path, const std::string& variant,
                             std::string* error);

// Adds a point mass to a link (scenario "extra trunk mass"): mass, COM and tensor are recombined.
void add_point_mass(RobotModel& model, int link, double mass_kg, const Eigen::Vector3d& position_in_link);

// Directory of the shipped assets (set at build time; overridable with the DARWIN_ASSETS_DIR
// environment variable).
std::string default_assets_dir();

}  // namespace darwin::sim::ode
