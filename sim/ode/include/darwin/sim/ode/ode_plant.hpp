#pragma once
// The DARwIn-OP as an ODE 0.16 rigid-body simulation behind the Plant interface.
//
//   std::string err;
//   darwin::sim::ode::OdePlantConfig cfg;                  // defaults: shipped assets, 1 ms, dWorldStep
//   cfg.scenario = *darwin::sim::ode::load_scenario(".../assets/scenarios/stand.yaml", &err);
//   auto plant = darwin::sim::ode::make_ode_plant(cfg, &err);   // nullptr + err on any problem
//   plant->set_servo_command(i, cmd); plant->advance(0.008); plant->imu(); ...
//
// Units SI, world frame x forward (initial heading), y left, z up, origin on the ground midway
// between the two sole centres at t = 0. Every constant's source is in sim/ode/README.md.
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "darwin/sim/ode/imu_model.hpp"  // ImuParams
#include "darwin/sim/ode/model.hpp"
#include "darwin/sim/ode/mx28.hpp"
#include "darwin/sim/ode/scenario.hpp"
#include "darwin/sim/plant.hpp"

namespace darwin::sim::ode {

struct ContactParams {
  double mu = 1.0;              // Coulomb friction (Webots default coulombFriction; notes' model)
  double soft_erp = 0.2;        // per-contact ERP  } at 1 ms: k = ERP/(h*CFM) = 2e6 N/m,
  double soft_cfm = 1e-4;       // per-contact CFM  } c = (1-ERP)/CFM = 8e3 N*s/m per contact point
  double surface_layer = 0.001; // m, ODE contact surface layer: keeps all sole contacts alive (notes)
  double max_correcting_vel = 0.1;  // m/s, dWorldSetContactMaxCorrectingVel
  double bounce = 0.0;
  int max_contacts_per_pair = 4;    // box-plane gives at most 4
  bool self_collision = true;       // robot links with each other
  int self_collision_min_tree_distance = 3;  // links closer than this in the kinematic tree never collide
};

struct FallParams {
  double max_tilt_rad = 0.8;        // trunk z axis vs plane normal (46 deg: past any recoverable lean)
  double min_trunk_height_m = 0.24; // trunk origin above the ground: 0.315 m standing in walkready,
                                    // the walking engine lowers it by its z_offset (20 mm); a limp
                                    // robot folds to 0.23 m on its knee stops
};

// Dantzig: dWorldStep, ODE's direct LCP solver: exact up to round-off, so no result depends on an
// iteration count (the default; the convergence study in sim/README.md says why).
// QuickStep: ODE's iterative projected Gauss-Seidel, quickstep_iterations sweeps: faster, but under
// walking loads it is not converged below ~100 iterations (sim/README.md has the table).
enum class OdeSolver { QuickStep, Dantzig };

struct OdePlantConfig {
  std::string urdf_path;        // empty = <assets>/darwin-op.urdf
  std::string servo_map_path;   // empty = <assets>/darwin-op-servos.yaml
  std::string variants_path;    // empty = <assets>/darwin-op-variants.yaml
  std::string torso_com_variant;  // empty = scenario's choice, else the URDF's value

  double step_s = 0.001;
  OdeSolver solver = OdeSolver::Dantzig;
  // Servo reactions routed up the tree to bodies with inertia about them (ode_world.cpp): exact, so
  // the motion is the same either way with dWorldStep; without it QuickStep at 10-20 iterations
  // explodes. A switch for the test that shows the equivalence.
  bool route_servo_reactions = true;
  int quickstep_iterations = 30;  // solver = QuickStep only
  double quickstep_sor = 1.3;     // ODE default over-relaxation
  // Threads for QuickStep (ODE's built-in thread pool, dWorldSetStepThreadingImplementation);
  // 1 = ODE's single-threaded path in the calling thread (sim/ode/README.md: threads do not pay).
  int threads = 1;
  double world_erp = 0.2;         // joint error reduction (ODE default)
  double world_cfm = 1e-5;        // ODE/Webots default
  double gravity = 9.81;

  ContactParams contact;
  Mx28Params servo;
  ImuParams imu;
  FallParams fall;
  double supply_voltage_v = 12.0;
  bool joint_stops = true;        // URDF <limit> lower/upper as soft ODE stops
  bool hang_trunk = false;        // robot on a stand: trunk welded to the world at its start pose,
  double hang_lift_m = 0.1;       // ... raised this far so that the feet swing free
  // Before t = 0 the robot is left to settle this long under its start commands (only if the servos
  // start powered and torque-on): the servos give ~3 deg under the body's weight, so a robot placed
  // in the unloaded pose sinks about 1.3 mm and sways 14 mm fore-aft in the first half second. After
  // settling it is moved back horizontally over the origin, and time and events restart at 0.
  double settle_s = 1.0;
  double fsr_inset_m = 0.0;       // FSR positions inset from the sole corners
  double fsr_loaded_threshold_n = 0.5;  // FootSensors::loaded above this total (FSR minimum 0.493 N)
  std::uint64_t seed = 1;

  Scenario scenario;
  std::string scenario_path;  // if set, loaded at construction and replaces `scenario`
};

struct PlantEvent {
  double time_s = 0.0;
  std::string kind;    // "fall", "push_start", "push_end", "button_down", "button_up", "power_on", "power_off",
                       // "held" (a held segment starts; detail says which), "released"
  std::string detail;
};

// Ground truth, world frame, SI. Angles ZYX (yaw about z, then pitch about y, then roll about x).
struct GroundTruth {
  double time_s = 0.0;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  // trunk link origin
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  bool cop_valid = false;
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();     // both feet (= ZMP on flat ground), world x/y
  std::array<bool, 2> foot_cop_valid{};              // index by Foot
  std::array<Eigen::Vector2d, 2> foot_cop{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::array<double, 2> foot_force_n{};               // normal ground reaction on each foot
  // Each sole's bottom centre (world) and heading (yaw of its x axis): the actual support points that
  // a foot-relative CoP or ZMP error is measured from.
  std::array<Eigen::Vector3d, 2> sole_position{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, 2> sole_yaw{};
  std::array<double, 2> sole_roll{}, sole_pitch{};  // ZYX, like the trunk: a sole meeting the ground on an edge
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
  std::array<double, kServoCount> joint_angles{};     // true servo angles (rad), index = ID - 1
  std::array<double, kServoCount> joint_torques{};    // servo output torque of the last step (N*m, servo sign)
  bool fallen = false;
};

class OdePlant final : public Plant {
 public:
  ~OdePlant() override;
  OdePlant(const OdePlant&) = delete;
  OdePlant& operator=(const OdePlant&) = delete;

  // --- Plant ---
  void set_servo_power(bool on) override;
  void set_servo_command(int index, const ServoCommand& command) override;
  void advance(double dt_s) override;
  double time_s() const override;
  ServoState servo_state(int index) const override;
  ImuState imu() const override;
  // FSR cells at the sole corners (inset by fsr_inset_m), sole frame x forward, y left, origin at the
  // sole's bottom centre: [0] front-left, [1] front-right, [2] rear-right, [3] rear-left. The real
  // board's cell numbering is UNCONFIRMED (dynamixel-cm730-mx28.md §7); the bus side maps them.
  FootSensors foot(Foot foot) const override;
  double supply_voltage_v() const override;
  std::uint8_t buttons() const override;

  // --- beyond the Plant interface ---
  const RobotModel& model() const;
  const OdePlantConfig& config() const;
  const Scenario& scenario() const;
  std::int64_t step_count() const;
  bool servo_power() const;
  ServoCommand servo_command(int index) const;

  GroundTruth ground_truth() const;
  bool fallen() const;
  std::optional<double> fall_time_s() const;
  const std::vector<PlantEvent>& events() const;  // in time order, never cleared

  double joint_angle(int joint) const;  // true hinge angle (rad), index into model().joints
  double joint_rate(int joint) const;
  Eigen::Isometry3d link_pose(int link) const;  // link frame in the world
  Eigen::Vector3d center_of_mass() const;
  double motor_torque(int servo_index) const;   // electrical torque tau_s*u - b*w (N*m)
  // Wall-clock time spent inside physics steps since construction (settling excluded), for benches.
  double physics_wall_s() const;
  int ground_contact_count() const;
  int self_contact_count() const;                // robot-robot contacts in the last step

  // Adds a push now (force world frame, point in the trunk frame), on top of the scenario's.
  void push(const Eigen::Vector3d& force_world_n, const Eigen::Vector3d& point_trunk_m, double duration_s);
  // Test rig: welds a link to the world where it is. Returns a handle for lock_torque().
  int lock_link_to_world(int link);
  // Torque (world frame, N*m) the weld of lock_link_to_world() applied to that link in the last step.
  Eigen::Vector3d lock_torque(int handle) const;

 private:
  friend std::unique_ptr<OdePlant> make_ode_plant(const OdePlantConfig&, std::string*);
  struct Impl;
  explicit OdePlant(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Builds a plant. Every contract of the config is checked here; on failure returns nullptr and a
// message naming the parameter (or the file, key and line).
std::unique_ptr<OdePlant> make_ode_plant(const OdePlantConfig& config, std::string* error);

}  // namespace darwin::sim::ode
