#pragma once
// The ODE side of the plant (internal): world, space and ground plane; one body per model link,
// created at the zero pose; hinges and their joint-stop motors; collision filtering and the contact
// callback; the joint-torque routing; one solver step. The rest of the plant (servos, sensors,
// events) is plain C++ on top of what this class reads out of ODE.
//
// The order of creation (bodies, then per joint its hinge and stop motor, then welds) is the order
// ODE builds its rows in: it is part of a seeded run's identity, keep it.
#include <ode/ode.h>

#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "darwin/sim/ode/model.hpp"
#include "darwin/sim/ode/ode_plant.hpp"

namespace darwin::sim::ode {

// dInitODE2 once per process, ODE's per-thread data once per calling thread (advance() may be
// called from another thread than the one that built the plant).
void ensure_ode_initialised();

class OdeWorld {
 public:
  struct GroundContactForce {
    int link;
    Eigen::Vector3d point;  // world
    Eigen::Vector3d force;  // on the link, world
  };

  // Builds the world for `model` (which must outlive it) under the config's solver, contact,
  // armature and thread settings, the bodies at the zero pose. nullptr + error if ODE's threading
  // cannot be set up.
  static std::unique_ptr<OdeWorld> create(const RobotModel& model, const OdePlantConfig& config,
                                          const Eigen::Vector3d& ground_normal, std::string* error);
  ~OdeWorld();
  OdeWorld(const OdeWorld&) = delete;
  OdeWorld& operator=(const OdeWorld&) = delete;

  // --- placing the robot ---
  // Every body at its link's pose (index = link), at rest.
  void set_link_poses_at_rest(const std::vector<Eigen::Isometry3d>& link_poses);
  // Moves every body by d (world), keeping velocities; a hang weld is re-fixed at the new place.
  void shift_bodies(const Eigen::Vector3d& d);
  // The robot on a stand: `link` welded to the world where it is.
  void hang(int link);
  // Test rig: welds `link` to the world where it is, with force feedback. Handle, or -1 for a bad link.
  int weld_to_world(int link);
  // Torque (world frame) the weld applied to its link in the last step; zero for a bad handle.
  Eigen::Vector3d weld_torque(int handle) const;
  // The trunk in a person's hands (scenario `held`): `link` becomes an ODE kinematic body, or dynamic
  // again (keeping its last velocity). Kinematic rather than a stiff joint to the world that is moved:
  // a kinematic body follows the commanded motion exactly, so the IMU reads exactly the commanded
  // rate and orientation (what a calibration test compares against), it adds no solver rows, and the
  // limbs' and the ground's reactions cannot move it (hands are far stiffer than the robot's joints);
  // a driven weld would lag by its ERP correction and pass the limbs' swinging on to the trunk. While
  // kinematic the body integrates its rotation exactly (ODE's finite rotation mode) and makes no
  // ground contacts (both sides immovable: nothing to solve).
  void set_kinematic(int link, bool on);
  // Puts a kinematic `link` at `now` (link frame) moving so that the next step() of h seconds ends
  // at `next`.
  void drive_kinematic(int link, const Eigen::Isometry3d& now, const Eigen::Isometry3d& next, double h);

  // --- state ---
  int link_count() const { return static_cast<int>(bodies_.size()); }
  int joint_count() const { return static_cast<int>(hinges_.size()); }
  int servo_of_joint(int joint) const { return joint_servo_[joint]; }  // -1 = passive
  Eigen::Isometry3d link_pose(int link) const;  // link frame in the world
  Eigen::Vector3d point_velocity(int link, const Eigen::Vector3d& point_world) const;
  Eigen::Vector3d angular_velocity(int link) const;
  Eigen::Vector3d center_of_mass() const;
  // Hinge angle and rate: read once after each step (the servo drive of the next step and the
  // sensors see the same state; ODE's atan2-based getHingeAngle is not cheap), directly from ODE
  // after the robot was placed or moved.
  double joint_angle(int joint) const;
  double joint_rate(int joint) const;
  void refresh_joint_state();  // reads the hinges if they moved since the last read

  // --- inputs of the next step ---
  // Arms the stop motor of every joint within kStopMargin of a limit, disarms the others
  // (nothing with joint_stops off).
  void update_joint_stops();
  void add_force_at(int link, const Eigen::Vector3d& force_world, const Eigen::Vector3d& point_world);
  // Torque t about hinge j (child +t*a, parent -t*a), routed up the tree; applied by the next step().
  void add_joint_torque(int joint, double torque);

  // --- one step of h seconds ---
  // Applies the joint torques, finds the contacts, solves and integrates, reads the hinges and the
  // ground contacts' forces.
  void step(double h);
  const std::vector<GroundContactForce>& ground_contact_forces() const { return contact_forces_; }
  int ground_contact_count() const { return static_cast<int>(ground_contacts_.size()); }
  int self_contact_count() const { return n_self_; }  // robot-robot contacts in the last step

 private:
  struct GroundContact {
    dJointID joint;
    int link;
    Eigen::Vector3d pos;
    int fb;  // index into feedback_, -1 = none
  };
  struct Weld {
    dJointID joint;
    std::unique_ptr<dJointFeedback> fb;
  };

  OdeWorld(const RobotModel& model, const OdePlantConfig& config);
  void compute_tree_distances();
  void build_bodies_at_zero_pose();
  void read_joints();
  static void near_callback(void* data, dGeomID o1, dGeomID o2);
  void collide_pair(dGeomID o1, dGeomID o2);

  const RobotModel& model_;
  ContactParams contact_;
  Mx28Params servo_;  // armature
  OdeSolver solver_;
  bool joint_stops_;
  bool route_reactions_;
  unsigned long ode_seed_;

  dWorldID world_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;  // threads > 1 only
  dThreadingThreadPoolID thread_pool_ = nullptr;
  dSpaceID space_ = nullptr;
  dGeomID ground_ = nullptr;
  dJointGroupID contact_group_ = nullptr;
  std::vector<dBodyID> bodies_;
  std::vector<dJointID> hinges_, amotors_;
  std::vector<int> joint_servo_;             // servo index per joint, -1 = passive
  std::vector<Eigen::Vector3d> body_couple_;  // servo couples of this step per body, world frame
  std::vector<double> joint_q_, joint_qd_;
  bool joint_cache_valid_ = false;
  std::vector<int> geom_link_;  // link per geom (the geom's data is its index here)
  std::vector<std::vector<int>> tree_distance_;

  std::vector<dJointFeedback> feedback_;
  std::vector<GroundContact> ground_contacts_;
  std::vector<GroundContactForce> contact_forces_;
  int n_self_ = 0;

  std::vector<Weld> welds_;
  dJointID hang_ = nullptr;
};

}  // namespace darwin::sim::ode
