// OdePlant: the glue between the ODE world (ode_world), the MX-28 servos (mx28), the sensors
// (imu_model, fsr_model) and the scenario (scenario_events, start_pose). One physics step is
// step(); make_ode_plant builds and places the robot and lets it settle.
#include "darwin/sim/ode/ode_plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "check_config.hpp"
#include "darwin/sim/ode/fsr_model.hpp"
#include "darwin/sim/ode/imu_model.hpp"
#include "held_trunk.hpp"
#include "ode_world.hpp"
#include "scenario_events.hpp"
#include "start_pose.hpp"

namespace darwin::sim::ode {
namespace {

std::string join_path(const std::string& dir, const std::string& file) { return dir + "/" + file; }

ImuModel make_imu(const OdePlantConfig& cfg, const RobotModel& m) {
  return ImuModel(cfg.imu, m.frames[m.accelerometer_frame].pose.linear(), m.frames[m.gyro_frame].pose.linear(), cfg.gravity,
                  cfg.step_s, cfg.seed);
}

FsrModel make_fsr(const OdePlantConfig& cfg, const RobotModel& m, const Eigen::Vector3d& ground_normal, int f) {
  const auto& sole = m.links[m.foot_link[f]].shapes[m.sole_shape[f]];
  return FsrModel(sole.box_size.head<2>(), cfg.fsr_inset_m, cfg.fsr_loaded_threshold_n, ground_normal);
}

}  // namespace

struct OdePlant::Impl {
  Impl(const OdePlantConfig& config, RobotModel robot)
      : cfg(config),
        model(std::move(robot)),
        h(config.step_s),
        ground_normal(Eigen::AngleAxisd(config.scenario.slope_rad, config.scenario.slope_axis) * Eigen::Vector3d::UnitZ()),
        power(config.scenario.servo_power),
        feet{make_fsr(cfg, model, ground_normal, 0), make_fsr(cfg, model, ground_normal, 1)},
        imu(make_imu(cfg, model)),
        inputs(config.scenario.pushes, config.scenario.buttons),
        held(config.scenario.held),
        falls(config.fall) {
    for (auto& s : servos) s.set_params(cfg.servo);
  }

  OdePlantConfig cfg;  // paths resolved, scenario loaded
  RobotModel model;    // declared before `world`, which refers to it
  double h;
  Eigen::Vector3d ground_normal;
  std::unique_ptr<OdeWorld> world;

  std::array<Mx28Servo, kServoCount> servos;
  std::array<ServoCommand, kServoCount> commands{};
  bool power;

  std::int64_t steps = 0;
  double target_time = 0.0;
  double physics_wall_s = 0.0;  // inside advance()

  std::array<FsrModel, 2> feet;  // index by Foot
  PressureCentre ground_reaction;  // all ground contacts, feet or not
  // Ground-truth CoPs: kept from the last loaded step while unloaded (GroundTruth flags them invalid).
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, 2> foot_cop{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};

  ImuModel imu;

  std::vector<PlantEvent> events;
  ScenarioInputs inputs;
  HeldTrunk held;
  bool holding_enabled = true;  // off while settling (scenario time starts after it)
  FallDetector falls;

  double time() const { return static_cast<double>(steps) * h; }
  void event(const std::string& kind, const std::string& detail) { events.push_back({time(), kind, detail}); }

  // The scenario's start counts: bodies placed, servos holding them (torque as the scenario says).
  void place_start_pose() {
    world->set_link_poses_at_rest(
        start_link_poses(model, cfg.scenario.start_counts, ground_normal, cfg.hang_trunk ? cfg.hang_lift_m : 0.0));
    for (int s = 0; s < kServoCount; ++s) {
      const double a = counts_to_rad(cfg.scenario.start_counts[s]);
      servos[s].reset(a);
      ServoCommand c;
      c.torque_enabled = cfg.scenario.torque_on;
      c.goal_position_rad = a;
      commands[s] = c;
    }
  }

  Eigen::Isometry3d sole_pose(int f) const { return sole_bottom_pose(model, world->link_pose(model.foot_link[f]), f); }

  // --- one physics step ---------------------------------------------------------------------------
  void step() {
    apply_scenario_inputs();
    apply_hold();
    drive_servos();
    world->step(h);
    ++steps;
    read_foot_sensors();
    const Eigen::Isometry3d trunk = world->link_pose(model.trunk_link);
    const Eigen::Vector3d accel_point = trunk * model.frames[model.accelerometer_frame].pose.translation();
    imu.update(world->point_velocity(model.trunk_link, accel_point), trunk.linear(), world->angular_velocity(model.trunk_link));
    if (held.current() < 0) falls.update(time(), trunk, ground_normal, events);  // not while in someone's hands
  }

  // The scenario's `held` segments: the trunk kinematic and on its trajectory while one acts.
  void apply_hold() {
    if (held.empty() || !holding_enabled) return;
    const double t = time();
    const int k = held.segment_at(t);
    const int trunk = model.trunk_link;
    if (k != held.current()) {
      if (k < 0) {
        world->set_kinematic(trunk, false);
        held.release();
        event("released", "");
        return;
      }
      // A segment that follows the previous one without a gap takes the trunk where it left it.
      const Eigen::Isometry3d from = held.current() >= 0 ? held.end_pose() : world->link_pose(trunk);
      if (held.current() < 0) world->set_kinematic(trunk, true);
      held.begin(k, from);
      event("held", held.describe(k));
    }
    if (k < 0) return;
    world->drive_kinematic(trunk, held.pose_at(t), held.pose_at(t + h), h);
  }

  void apply_scenario_inputs() {
    inputs.update(time(), events);
    if (inputs.active_pushes().empty()) return;
    const Eigen::Isometry3d trunk = world->link_pose(model.trunk_link);
    for (const Push& p : inputs.active_pushes()) world->add_force_at(model.trunk_link, p.force_world_n, trunk * p.point_trunk_m);
  }

  void drive_servos() {
    const double V = cfg.supply_voltage_v;
    world->refresh_joint_state();
    world->update_joint_stops();
    for (int j = 0; j < world->joint_count(); ++j) {
      const int s = world->servo_of_joint(j);
      if (s < 0) continue;
      const double sign = model.servos[s].sign;
      // Force-based servo (mx28.hpp): no solver row, one explicit torque about the hinge axis.
      const double tau =
          servos[s].drive(commands[s], power, V, model.servo_from_joint(s, world->joint_angle(j)), world->joint_rate(j) * sign, h);
      world->add_joint_torque(j, sign * tau);
    }
  }

  void read_foot_sensors() {
    for (int f = 0; f < 2; ++f) feet[f].begin_step(sole_pose(f));
    ground_reaction.clear();
    for (const auto& c : world->ground_contact_forces()) {
      ground_reaction.add(std::max(0.0, c.force.dot(ground_normal)), c.point);
      for (int f = 0; f < 2; ++f)
        if (c.link == model.foot_link[f]) feet[f].add_contact(c.point, c.force);
    }
    for (int f = 0; f < 2; ++f) {
      feet[f].end_step();
      if (feet[f].ground_truth().valid()) foot_cop[f] = feet[f].ground_truth().xy();
    }
    if (ground_reaction.valid()) cop = ground_reaction.xy();
  }

  // Runs the start commands for `duration` with no scenario inputs, then re-centres the robot over
  // the origin and restarts the clock.
  void settle(double duration) {
    ScenarioInputs scenario_inputs = std::move(inputs);
    inputs = ScenarioInputs();
    holding_enabled = false;
    const std::int64_t n = static_cast<std::int64_t>(std::llround(duration / h));
    for (std::int64_t i = 0; i < n; ++i) step();
    inputs = std::move(scenario_inputs);
    holding_enabled = true;
    const Eigen::Vector3d mid = 0.5 * (sole_pose(0).translation() + sole_pose(1).translation());
    Eigen::Vector3d shift(-mid.x(), -mid.y(), 0.0);
    shift -= ground_normal * ground_normal.dot(shift);  // stay on a sloped ground
    world->shift_bodies(shift);
    steps = 0;
    target_time = 0.0;
    events.clear();
    falls.reset();
  }

  void check_joint(int j) const {
    if (j < 0 || j >= world->joint_count()) throw std::out_of_range("OdePlant: joint index " + std::to_string(j));
  }
};

// ------------------------------------------------------------------------------------------------

std::unique_ptr<OdePlant> make_ode_plant(const OdePlantConfig& config, std::string* error) {
  auto fail = [&](const std::string& m) -> std::unique_ptr<OdePlant> {
    if (error) *error = m;
    return nullptr;
  };
  if (const std::string e = check_config(config); !e.empty()) return fail(e);
  ensure_ode_initialised();
  OdePlantConfig c = config;
  const std::string assets = default_assets_dir();
  if (c.urdf_path.empty()) c.urdf_path = join_path(assets, "darwin-op.urdf");
  if (c.servo_map_path.empty()) c.servo_map_path = join_path(assets, "darwin-op-servos.yaml");
  if (c.variants_path.empty()) c.variants_path = join_path(assets, "darwin-op-variants.yaml");
  std::string err;
  if (!c.scenario_path.empty()) {
    auto s = load_scenario(c.scenario_path, &err);
    if (!s) return fail(err);
    c.scenario = *s;
  }
  const Scenario& scen = c.scenario;
  for (size_t i = 0; i < scen.pushes.size(); ++i) {
    const auto& p = scen.pushes[i];
    if (!p.force_world_n.allFinite() || !p.point_trunk_m.allFinite() || p.start_s < 0 || !(p.duration_s > 0))
      return fail("scenario push " + std::to_string(i) + ": time/duration/force/point must be finite, duration > 0");
  }
  if (c.hang_trunk && !scen.held.empty()) return fail("scenario 'held' and OdePlantConfig.hang_trunk exclude each other");
  auto model = load_robot_model(c.urdf_path, c.servo_map_path, &err);
  if (!model) return fail(err);
  const std::string variant = !c.torso_com_variant.empty() ? c.torso_com_variant : scen.torso_com_variant;
  if (!variant.empty() && !apply_torso_com_variant(*model, c.variants_path, variant, &err)) return fail(err);
  if (scen.extra_trunk_mass_kg > 0.0)
    add_point_mass(*model, model->trunk_link, scen.extra_trunk_mass_kg, scen.extra_trunk_mass_position_m);

  auto impl = std::make_unique<OdePlant::Impl>(c, std::move(*model));
  const auto& m = impl->model;
  impl->world = OdeWorld::create(m, impl->cfg, impl->ground_normal, &err);
  if (!impl->world) return fail(err);
  impl->place_start_pose();
  if (c.hang_trunk) impl->world->hang(m.trunk_link);
  // The accelerometer starts out reading gravity (the robot is at rest).
  impl->imu.reset_at_rest(impl->world->link_pose(m.trunk_link).linear());
  if (c.settle_s > 0.0 && scen.servo_power && scen.torque_on && !c.hang_trunk) impl->settle(c.settle_s);
  impl->event(impl->power ? "power_on" : "power_off", "start");
  return std::unique_ptr<OdePlant>(new OdePlant(std::move(impl)));
}

OdePlant::OdePlant(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OdePlant::~OdePlant() = default;

void OdePlant::set_servo_power(bool on) {
  if (on != impl_->power) impl_->event(on ? "power_on" : "power_off", "");
  impl_->power = on;
}

void OdePlant::set_servo_command(int index, const ServoCommand& command) {
  if (index < 0 || index >= kServoCount) return;
  impl_->commands[index] = command;
}

void OdePlant::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  ensure_ode_initialised();
  impl_->target_time += dt_s;
  const auto t0 = std::chrono::steady_clock::now();
  while (impl_->time() + 0.5 * impl_->h <= impl_->target_time) impl_->step();
  impl_->physics_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double OdePlant::time_s() const { return impl_->time(); }

ServoState OdePlant::servo_state(int index) const {
  ServoState st;
  if (index < 0 || index >= kServoCount) return st;
  const auto& m = impl_->model;
  const int j = m.servos[index].joint_index;
  const auto& servo = impl_->servos[index];
  st.position_rad = servo.quantize(m.servo_from_joint(index, impl_->world->joint_angle(j)));
  st.velocity_rad_s = impl_->world->joint_rate(j) * m.servos[index].sign;
  const double ts = impl_->cfg.servo.stall_torque(impl_->cfg.supply_voltage_v);
  st.load_fraction = std::clamp(servo.motor_torque() / ts, -1.0, 1.0);
  st.voltage_v = impl_->cfg.supply_voltage_v;
  st.temperature_c = 35.0;
  return st;
}

ImuState OdePlant::imu() const { return impl_->imu.state(); }
FootSensors OdePlant::foot(Foot f) const { return impl_->feet[static_cast<int>(f)].sensors(); }
double OdePlant::supply_voltage_v() const { return impl_->cfg.supply_voltage_v; }
std::uint8_t OdePlant::buttons() const { return impl_->inputs.buttons(); }

const RobotModel& OdePlant::model() const { return impl_->model; }
const OdePlantConfig& OdePlant::config() const { return impl_->cfg; }
const Scenario& OdePlant::scenario() const { return impl_->cfg.scenario; }
std::int64_t OdePlant::step_count() const { return impl_->steps; }
bool OdePlant::servo_power() const { return impl_->power; }
ServoCommand OdePlant::servo_command(int index) const { return impl_->commands.at(index); }
bool OdePlant::fallen() const { return impl_->falls.fallen(); }
std::optional<double> OdePlant::fall_time_s() const { return impl_->falls.fall_time_s(); }
const std::vector<PlantEvent>& OdePlant::events() const { return impl_->events; }
double OdePlant::joint_angle(int j) const {
  impl_->check_joint(j);
  return impl_->world->joint_angle(j);
}
double OdePlant::joint_rate(int j) const {
  impl_->check_joint(j);
  return impl_->world->joint_rate(j);
}
Eigen::Isometry3d OdePlant::link_pose(int link) const { return impl_->world->link_pose(link); }
Eigen::Vector3d OdePlant::center_of_mass() const { return impl_->world->center_of_mass(); }
double OdePlant::motor_torque(int s) const { return impl_->servos.at(s).motor_torque(); }
double OdePlant::physics_wall_s() const { return impl_->physics_wall_s; }
int OdePlant::ground_contact_count() const { return impl_->world->ground_contact_count(); }
int OdePlant::self_contact_count() const { return impl_->world->self_contact_count(); }

GroundTruth OdePlant::ground_truth() const {
  GroundTruth g;
  const auto& I = *impl_;
  g.time_s = I.time();
  const Eigen::Isometry3d T = I.world->link_pose(I.model.trunk_link);
  g.base_position = T.translation();
  const Eigen::Matrix3d& R = T.linear();
  g.yaw = std::atan2(R(1, 0), R(0, 0));
  g.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  g.roll = std::atan2(R(2, 1), R(2, 2));
  g.base_linear_velocity = I.world->point_velocity(I.model.trunk_link, g.base_position);
  g.base_angular_velocity = I.world->angular_velocity(I.model.trunk_link);
  g.com = I.world->center_of_mass();
  g.cop_valid = I.ground_reaction.valid();
  g.cop = I.cop;
  for (int f = 0; f < 2; ++f) {
    g.foot_cop_valid[f] = I.feet[f].ground_truth().valid();
    g.foot_force_n[f] = I.feet[f].ground_truth().force_n();
    const Eigen::Isometry3d sole = I.sole_pose(f);
    g.sole_position[f] = sole.translation();
    const Eigen::Matrix3d& Rs = sole.linear();
    g.sole_yaw[f] = std::atan2(Rs(1, 0), Rs(0, 0));
    g.sole_pitch[f] = std::asin(std::clamp(-Rs(2, 0), -1.0, 1.0));
    g.sole_roll[f] = std::atan2(Rs(2, 1), Rs(2, 2));
  }
  g.foot_cop = I.foot_cop;
  g.push_force = I.inputs.total_push_force();
  for (int s = 0; s < kServoCount; ++s) {
    g.joint_angles[s] = I.model.servo_from_joint(s, I.world->joint_angle(I.model.servos[s].joint_index));
    g.joint_torques[s] = I.servos[s].output_torque();
  }
  g.fallen = I.falls.fallen();
  return g;
}

void OdePlant::push(const Eigen::Vector3d& force, const Eigen::Vector3d& point, double duration) {
  if (!force.allFinite() || !point.allFinite() || !(duration > 0.0)) return;
  Push p;
  p.start_s = impl_->time();
  p.duration_s = duration;
  p.force_world_n = force;
  p.point_trunk_m = point;
  impl_->inputs.add_push(p);
}

int OdePlant::lock_link_to_world(int link) { return impl_->world->weld_to_world(link); }
Eigen::Vector3d OdePlant::lock_torque(int handle) const { return impl_->world->weld_torque(handle); }

}  // namespace darwin::sim::ode
