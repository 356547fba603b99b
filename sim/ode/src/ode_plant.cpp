#include "darwin/sim/ode/ode_plant.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <mutex>
#include <random>
#include <sstream>

namespace darwin::sim::ode {
namespace {

void ensure_ode_initialised() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}

void to_ode(const Eigen::Matrix3d& R, dMatrix3 out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r * 4 + c] = R(r, c);
    out[r * 4 + 3] = 0.0;
  }
}

Eigen::Matrix3d from_ode(const dReal* m) {
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = m[r * 4 + c];
  return R;
}

Eigen::Vector3d vec(const dReal* v) { return {v[0], v[1], v[2]}; }

std::string check_config(const OdePlantConfig& c) {
  auto bad = [](const std::string& name, const std::string& rule) { return "OdePlantConfig." + name + " " + rule; };
  if (!(c.step_s > 0.0 && c.step_s <= 0.02)) return bad("step_s", "must be in (0, 0.02] s");
  if (c.quickstep_iterations < 1 || c.quickstep_iterations > 1000) return bad("quickstep_iterations", "must be 1..1000");
  if (c.threads < 1 || c.threads > 16) return bad("threads", "must be 1..16");
  if (!(c.quickstep_sor > 0.0 && c.quickstep_sor < 2.0)) return bad("quickstep_sor", "must be in (0, 2)");
  if (!(c.world_erp >= 0.0 && c.world_erp <= 1.0)) return bad("world_erp", "must be in [0, 1]");
  if (!(c.world_cfm >= 0.0)) return bad("world_cfm", "must be >= 0");
  if (!(c.gravity >= 0.0)) return bad("gravity", "must be >= 0");
  const auto& k = c.contact;
  if (!(k.mu >= 0.0)) return bad("contact.mu", "must be >= 0");
  if (!(k.soft_erp >= 0.0 && k.soft_erp <= 1.0)) return bad("contact.soft_erp", "must be in [0, 1]");
  if (!(k.soft_cfm >= 0.0)) return bad("contact.soft_cfm", "must be >= 0");
  if (!(k.surface_layer >= 0.0 && k.surface_layer < 0.01)) return bad("contact.surface_layer", "must be in [0, 0.01) m");
  if (!(k.max_correcting_vel > 0.0)) return bad("contact.max_correcting_vel", "must be > 0");
  if (!(k.bounce >= 0.0 && k.bounce <= 1.0)) return bad("contact.bounce", "must be in [0, 1]");
  if (k.max_contacts_per_pair < 1 || k.max_contacts_per_pair > 16) return bad("contact.max_contacts_per_pair", "must be 1..16");
  if (k.self_collision_min_tree_distance < 1) return bad("contact.self_collision_min_tree_distance", "must be >= 1");
  const auto& s = c.servo;
  if (!(s.gear_ratio > 0.0)) return bad("servo.gear_ratio", "must be > 0");
  if (!(s.motor_kt > 0.0)) return bad("servo.motor_kt", "must be > 0");
  if (!(s.motor_resistance > 0.0)) return bad("servo.motor_resistance", "must be > 0");
  if (!(s.gear_efficiency > 0.0 && s.gear_efficiency <= 1.0)) return bad("servo.gear_efficiency", "must be in (0, 1]");
  if (!(s.max_duty > 0.0 && s.max_duty <= 1.0)) return bad("servo.max_duty", "must be in (0, 1]");
  if (!(s.armature >= 0.0)) return bad("servo.armature", "must be >= 0");
  // The servo torque is explicit (mx28.hpp): its back-EMF damping is stable only on the armature.
  if (s.armature_mode == ArmatureMode::None || !(s.back_emf_damping() * c.step_s < s.armature))
    return bad("servo.armature", "must be on the joints (armature_mode ChildInertia) and > back-EMF damping * step_s "
                                 "(the explicit servo drive is unstable without it)");
  if (!(s.coulomb_friction >= 0.0)) return bad("servo.coulomb_friction", "must be >= 0");
  if (!(s.viscous_friction >= 0.0)) return bad("servo.viscous_friction", "must be >= 0");
  if (!(s.backlash_rad >= 0.0 && s.backlash_rad < 0.2)) return bad("servo.backlash_rad", "must be in [0, 0.2) rad");
  if (s.encoder_counts < 0) return bad("servo.encoder_counts", "must be >= 0");
  if (!(s.integral_limit_duty > 0.0)) return bad("servo.integral_limit_duty", "must be > 0");
  if (!(c.supply_voltage_v >= 5.0 && c.supply_voltage_v <= 16.0)) return bad("supply_voltage_v", "must be in [5, 16] V");
  const auto& i = c.imu;
  const double nyquist = 0.5 / c.step_s;
  if (!(i.accel_noise_std_mps2 >= 0.0)) return bad("imu.accel_noise_std_mps2", "must be >= 0");
  if (!(i.gyro_noise_std_rad_s >= 0.0)) return bad("imu.gyro_noise_std_rad_s", "must be >= 0");
  if (!(i.accel_lowpass_hz >= 0.0 && i.accel_lowpass_hz < nyquist)) return bad("imu.accel_lowpass_hz", "must be in [0, 1/(2*step_s))");
  if (!(i.gyro_lowpass_hz >= 0.0 && i.gyro_lowpass_hz < nyquist)) return bad("imu.gyro_lowpass_hz", "must be in [0, 1/(2*step_s))");
  if (!i.accel_bias_mps2.allFinite() || !i.gyro_bias_rad_s.allFinite()) return bad("imu biases", "must be finite");
  if (!(c.fall.max_tilt_rad > 0.0)) return bad("fall.max_tilt_rad", "must be > 0");
  if (!(c.fall.min_trunk_height_m >= 0.0)) return bad("fall.min_trunk_height_m", "must be >= 0");
  if (!(c.hang_lift_m >= 0.0 && c.hang_lift_m <= 1.0)) return bad("hang_lift_m", "must be in [0, 1] m");
  if (!(c.settle_s >= 0.0 && c.settle_s <= 10.0)) return bad("settle_s", "must be in [0, 10] s");
  if (!(c.fsr_inset_m >= 0.0 && c.fsr_inset_m < 0.03)) return bad("fsr_inset_m", "must be in [0, 0.03) m");
  if (!(c.fsr_loaded_threshold_n >= 0.0)) return bad("fsr_loaded_threshold_n", "must be >= 0");
  return {};
}

constexpr double kStopMargin = 0.05;  // rad: stop constraint armed this close to a joint limit

std::string join_path(const std::string& dir, const std::string& file) { return dir + "/" + file; }

}  // namespace

struct OdePlant::Impl {
  OdePlantConfig cfg;
  RobotModel model;
  Scenario scen;
  double h = 0.001;

  dWorldID world = nullptr;
  dThreadingImplementationID threading = nullptr;  // threads > 1 only
  dThreadingThreadPoolID thread_pool = nullptr;
  dSpaceID space = nullptr;
  dGeomID ground = nullptr;
  dJointGroupID contact_group = nullptr;
  std::vector<dBodyID> bodies;
  std::vector<dJointID> hinges, amotors;
  std::vector<int> joint_servo;  // servo index per joint, -1 = passive
  std::vector<Eigen::Vector3d> body_couple;  // servo couples of this step per body, world frame
  // Hinge angles and rates of the current state, read once after each step (the servo drive of the
  // next step and the sensors see the same state; ODE's atan2-based getHingeAngle is not cheap).
  std::vector<double> joint_q, joint_qd;
  bool joint_cache_valid = false;
  std::vector<dGeomID> geoms;
  std::vector<int> geom_link, geom_shape;
  std::vector<std::vector<int>> tree_distance;
  Eigen::Vector3d ground_normal = Eigen::Vector3d::UnitZ();

  std::array<Mx28Servo, kServoCount> servos;
  std::array<ServoCommand, kServoCount> commands{};
  bool power = true;

  std::int64_t steps = 0;
  double target_time = 0.0;
  double physics_wall_s = 0.0;  // inside advance()
  unsigned long ode_seed = 0;

  struct Contact {
    dJointID joint;
    int link;
    Eigen::Vector3d pos;
    int fb;  // index into feedback, -1 = none
  };
  std::vector<dJointFeedback> feedback;
  std::vector<Contact> ground_contacts;
  int n_self = 0;

  std::array<FootSensors, 2> feet{};
  std::array<double, 2> foot_force{};
  std::array<bool, 2> foot_cop_valid{};
  std::array<Eigen::Vector2d, 2> foot_cop{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  bool cop_valid = false;
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();

  Eigen::Vector3d accel_filtered = Eigen::Vector3d::Zero(), gyro_filtered = Eigen::Vector3d::Zero();
  Eigen::Vector3d prev_point_velocity = Eigen::Vector3d::Zero();
  ImuState imu{};
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};

  std::vector<PlantEvent> events;
  bool fallen = false;
  std::optional<double> fall_time;
  std::vector<Push> pushes;  // scenario + ad hoc
  std::vector<bool> push_active;
  Eigen::Vector3d current_push = Eigen::Vector3d::Zero();
  std::uint8_t buttons = 0;

  struct Lock {
    dJointID joint;
    std::unique_ptr<dJointFeedback> fb;
  };
  std::vector<Lock> locks;
  dJointID hang = nullptr;

  ~Impl() {
    if (threading) {
      if (world) dWorldSetStepThreadingImplementation(world, nullptr, nullptr);
      dThreadingImplementationShutdownProcessing(threading);
      if (thread_pool) {
        dThreadingThreadPoolWaitIdleState(thread_pool);
        dThreadingFreeThreadPool(thread_pool);
      }
      dThreadingFreeImplementation(threading);
    }
    if (contact_group) dJointGroupDestroy(contact_group);
    if (space) dSpaceDestroy(space);  // destroys the geoms it holds
    if (ground) dGeomDestroy(ground);
    if (world) dWorldDestroy(world);  // destroys bodies and joints
  }

  double time() const { return static_cast<double>(steps) * h; }

  void event(const std::string& kind, const std::string& detail) { events.push_back({time(), kind, detail}); }

  // --- construction -----------------------------------------------------------------------------
  void compute_tree_distances() {
    const size_t n = model.links.size();
    std::vector<int> parent(n, -1), depth(n, 0);
    for (const auto& j : model.joints) parent[j.child_link] = j.parent_link;
    for (size_t i = 1; i < n; ++i) {
      int d = 0;
      for (int k = static_cast<int>(i); parent[k] >= 0; k = parent[k]) ++d;
      depth[i] = d;
    }
    tree_distance.assign(n, std::vector<int>(n, 0));
    for (size_t a = 0; a < n; ++a)
      for (size_t b = 0; b < n; ++b) {
        int x = static_cast<int>(a), y = static_cast<int>(b), d = 0;
        while (x != y) {
          if (depth[x] >= depth[y]) x = parent[x];
          else y = parent[y];
          ++d;
        }
        tree_distance[a][b] = d;
      }
  }

  void build_bodies_at_zero_pose() {
    const auto zero = model.forward_kinematics(Eigen::Isometry3d::Identity(), {});
    const size_t n = model.links.size();
    bodies.resize(n);
    body_couple.assign(n, Eigen::Vector3d::Zero());
    const bool bits_ok = n < 63;
    for (size_t i = 0; i < n; ++i) {
      const auto& l = model.links[i];
      dBodyID b = dBodyCreate(world);
      dMass m;
      dMassSetZero(&m);
      Eigen::Matrix3d I = l.inertia;
      if (cfg.servo.armature_mode == ArmatureMode::ChildInertia && l.parent_joint >= 0 &&
          joint_servo[l.parent_joint] >= 0) {
        const Eigen::Vector3d a = model.joints[l.parent_joint].axis;  // joint frame = this link's frame
        I += cfg.servo.armature * a * a.transpose();
      }
      dMassSetParameters(&m, l.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
      dBodySetMass(b, &m);
      const Eigen::Vector3d p = zero[i] * l.com;
      dBodySetPosition(b, p.x(), p.y(), p.z());
      dMatrix3 R;
      to_ode(zero[i].linear(), R);
      dBodySetRotation(b, R);
      dBodySetAutoDisableFlag(b, 0);
      bodies[i] = b;
      unsigned long collide = 1UL << 63;  // the ground
      if (cfg.contact.self_collision && bits_ok)
        for (size_t k = 0; k < n; ++k)
          if (tree_distance[i][k] >= cfg.contact.self_collision_min_tree_distance) collide |= 1UL << k;
      for (size_t s = 0; s < l.shapes.size(); ++s) {
        const auto& sh = l.shapes[s];
        dGeomID g = nullptr;
        switch (sh.type) {
          case CollisionShape::Type::Box: g = dCreateBox(space, sh.box_size.x(), sh.box_size.y(), sh.box_size.z()); break;
          case CollisionShape::Type::Sphere: g = dCreateSphere(space, sh.radius); break;
          case CollisionShape::Type::Cylinder: g = dCreateCylinder(space, sh.radius, sh.length); break;
        }
        dGeomSetBody(g, b);
        const Eigen::Vector3d off = sh.pose.translation() - l.com;  // body origin = COM, axes = link axes
        dGeomSetOffsetPosition(g, off.x(), off.y(), off.z());
        dMatrix3 GR;
        to_ode(sh.pose.linear(), GR);
        dGeomSetOffsetRotation(g, GR);
        dGeomSetCategoryBits(g, bits_ok ? (1UL << i) : ~0UL);
        dGeomSetCollideBits(g, bits_ok ? collide : ~0UL);
        dGeomSetData(g, reinterpret_cast<void*>(static_cast<std::intptr_t>(geoms.size())));
        geoms.push_back(g);
        geom_link.push_back(static_cast<int>(i));
        geom_shape.push_back(static_cast<int>(s));
      }
    }
    // Joints, created while every body sits in the zero pose: ODE takes that as hinge angle 0.
    hinges.resize(model.joints.size());
    amotors.resize(model.joints.size());
    for (size_t j = 0; j < model.joints.size(); ++j) {
      const auto& jm = model.joints[j];
      const Eigen::Isometry3d& T = zero[jm.child_link];
      const Eigen::Vector3d anchor = T.translation();
      const Eigen::Vector3d axis = T.linear() * jm.axis;
      // child = body1, parent = body2: the hinge angle is the child's rotation about +axis (model §7).
      dJointID hj = dJointCreateHinge(world, nullptr);
      dJointAttach(hj, bodies[jm.child_link], bodies[jm.parent_link]);
      dJointSetHingeAnchor(hj, anchor.x(), anchor.y(), anchor.z());
      dJointSetHingeAxis(hj, axis.x(), axis.y(), axis.z());
      dJointSetHingeParam(hj, dParamFMax, 0.0);
      hinges[j] = hj;
      // Stops live on a one-axis angular motor, enabled only near a limit, so that the servo's motor
      // row on the hinge never meets ODE's "powered at a stop" explicit-force fudge.
      dJointID am = dJointCreateAMotor(world, nullptr);
      dJointAttach(am, bodies[jm.child_link], bodies[jm.parent_link]);
      dJointSetAMotorMode(am, dAMotorUser);
      dJointSetAMotorNumAxes(am, 1);
      dJointSetAMotorAxis(am, 0, 1, axis.x(), axis.y(), axis.z());
      dJointSetAMotorParam(am, dParamFMax, 0.0);
      dJointSetAMotorParam(am, dParamLoStop, jm.lower);
      dJointSetAMotorParam(am, dParamHiStop, jm.upper);
      dJointSetAMotorAngle(am, 0, 0.0);
      dJointDisable(am);  // enabled only near a limit (costs no solver rows otherwise)
      amotors[j] = am;
    }
  }

  std::vector<double> start_joint_angles() const {
    std::vector<double> q(model.joints.size(), 0.0);
    for (int s = 0; s < kServoCount; ++s)
      q[model.servos[s].joint_index] = model.joint_from_servo(s, counts_to_rad(scen.start_counts[s]));
    return q;
  }

  // Lowest signed distance of any collision shape to the ground plane (through the origin).
  double lowest_point(const std::vector<Eigen::Isometry3d>& poses) const {
    double lowest = 1e9;
    for (size_t i = 0; i < model.links.size(); ++i)
      for (const auto& sh : model.links[i].shapes) {
        const Eigen::Isometry3d T = poses[i] * sh.pose;
        if (sh.type == CollisionShape::Type::Box) {
          for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3d corner(((c & 1) ? 0.5 : -0.5) * sh.box_size.x(), ((c & 2) ? 0.5 : -0.5) * sh.box_size.y(),
                                         ((c & 4) ? 0.5 : -0.5) * sh.box_size.z());
            lowest = std::min(lowest, ground_normal.dot(T * corner));
          }
        } else if (sh.type == CollisionShape::Type::Sphere) {
          lowest = std::min(lowest, ground_normal.dot(T.translation()) - sh.radius);
        } else {
          for (int k = 0; k < 32; ++k) {
            const double a = k * M_PI / 16.0;
            for (double z : {-0.5 * sh.length, 0.5 * sh.length})
              lowest = std::min(lowest, ground_normal.dot(T * Eigen::Vector3d(sh.radius * std::cos(a), sh.radius * std::sin(a), z)));
          }
        }
      }
    return lowest;
  }

  Eigen::Isometry3d sole_bottom_pose(const std::vector<Eigen::Isometry3d>& poses, int f) const {
    const auto& sh = model.links[model.foot_link[f]].shapes[model.sole_shape[f]];
    return poses[model.foot_link[f]] * sh.pose * Eigen::Translation3d(0, 0, -0.5 * sh.box_size.z());
  }

  // Start pose: feet level (on average), the sole centres' midpoint over the origin, lowest point on the ground.
  void place_start_pose() {
    const auto q = start_joint_angles();
    auto poses = model.forward_kinematics(Eigen::Isometry3d::Identity(), q);
    const Eigen::Quaterniond qr(sole_bottom_pose(poses, 0).linear()), ql(sole_bottom_pose(poses, 1).linear());
    Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
    root.linear() = qr.slerp(0.5, ql).conjugate().toRotationMatrix();
    poses = model.forward_kinematics(root, q);
    const Eigen::Vector3d mid = 0.5 * (sole_bottom_pose(poses, 0).translation() + sole_bottom_pose(poses, 1).translation());
    root.translation() -= Eigen::Vector3d(mid.x(), mid.y(), 0.0);
    poses = model.forward_kinematics(root, q);
    root.translation().z() -= lowest_point(poses) / ground_normal.z();
    if (cfg.hang_trunk) root.translation().z() += cfg.hang_lift_m;
    poses = model.forward_kinematics(root, q);
    for (size_t i = 0; i < bodies.size(); ++i) {
      const Eigen::Vector3d p = poses[i] * model.links[i].com;
      dBodySetPosition(bodies[i], p.x(), p.y(), p.z());
      dMatrix3 R;
      to_ode(poses[i].linear(), R);
      dBodySetRotation(bodies[i], R);
      dBodySetLinearVel(bodies[i], 0, 0, 0);
      dBodySetAngularVel(bodies[i], 0, 0, 0);
    }
    for (int s = 0; s < kServoCount; ++s) {
      const double a = counts_to_rad(scen.start_counts[s]);
      servos[s].reset(a);
      ServoCommand c;
      c.torque_enabled = scen.torque_on;
      c.goal_position_rad = a;
      commands[s] = c;
    }
    joint_cache_valid = false;
  }

  // --- stepping ---------------------------------------------------------------------------------
  static void near_callback(void* data, dGeomID o1, dGeomID o2) {
    auto* self = static_cast<Impl*>(data);
    self->collide_pair(o1, o2);
  }

  void collide_pair(dGeomID o1, dGeomID o2) {
    const auto& k = cfg.contact;
    const bool g1 = o1 == ground, g2 = o2 == ground;
    if (g1 && g2) return;
    dGeomID a = g1 ? o2 : o1, b = g1 ? o1 : o2;
    const bool with_ground = g1 || g2;
    const int la = geom_link[reinterpret_cast<std::intptr_t>(dGeomGetData(a))];
    int lb = -1;
    if (!with_ground) {
      lb = geom_link[reinterpret_cast<std::intptr_t>(dGeomGetData(b))];
      if (la == lb || tree_distance[la][lb] < k.self_collision_min_tree_distance) return;
    }
    dContact c[16];
    const int n = dCollide(a, b, k.max_contacts_per_pair, &c[0].geom, sizeof(dContact));
    for (int i = 0; i < n; ++i) {
      c[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM | (k.bounce > 0 ? dContactBounce : 0);
      c[i].surface.mu = k.mu;
      c[i].surface.soft_erp = k.soft_erp;
      c[i].surface.soft_cfm = k.soft_cfm;
      c[i].surface.bounce = k.bounce;
      c[i].surface.bounce_vel = 0.01;
      dJointID j = dJointCreateContact(world, contact_group, &c[i]);
      dJointAttach(j, dGeomGetBody(a), with_ground ? nullptr : dGeomGetBody(b));
      if (with_ground) {
        int fb = -1;
        if (ground_contacts.size() < feedback.size()) {
          fb = static_cast<int>(ground_contacts.size());
          dJointSetFeedback(j, &feedback[fb]);
        }
        ground_contacts.push_back({j, la, vec(c[i].geom.pos), fb});
      } else {
        ++n_self;
      }
    }
  }

  void apply_scenario_inputs() {
    const double t = time();
    current_push.setZero();
    const Eigen::Isometry3d trunk = link_pose(model.trunk_link);
    for (size_t i = 0; i < pushes.size(); ++i) {
      const auto& p = pushes[i];
      const bool active = t + 1e-12 >= p.start_s && t + 1e-12 < p.start_s + p.duration_s;
      if (active != push_active[i]) {
        std::ostringstream d;
        d << "push " << i << " F=(" << p.force_world_n.x() << " " << p.force_world_n.y() << " " << p.force_world_n.z() << ") N";
        event(active ? "push_start" : "push_end", d.str());
        push_active[i] = active;
      }
      if (!active) continue;
      const Eigen::Vector3d at = trunk * p.point_trunk_m;
      dBodyAddForceAtPos(bodies[model.trunk_link], p.force_world_n.x(), p.force_world_n.y(), p.force_world_n.z(), at.x(),
                         at.y(), at.z());
      current_push += p.force_world_n;
    }
    std::uint8_t bits = 0;
    for (const auto& b : scen.buttons)
      if (t + 1e-12 >= b.start_s && t + 1e-12 < b.start_s + b.duration_s) bits |= b.bits;
    if (bits != buttons) {
      for (int bit = 0; bit < 2; ++bit) {
        const std::uint8_t m = static_cast<std::uint8_t>(1u << bit);
        if ((bits & m) != (buttons & m)) event((bits & m) ? "button_down" : "button_up", bit == 0 ? "mode" : "start");
      }
      buttons = bits;
    }
  }

  void read_joints() {
    joint_q.resize(hinges.size());
    joint_qd.resize(hinges.size());
    for (size_t j = 0; j < hinges.size(); ++j) {
      joint_q[j] = dJointGetHingeAngle(hinges[j]);
      joint_qd[j] = dJointGetHingeAngleRate(hinges[j]);
    }
    joint_cache_valid = true;
  }
  double hinge_angle(size_t j) const { return joint_cache_valid ? joint_q[j] : dJointGetHingeAngle(hinges[j]); }
  double hinge_rate(size_t j) const { return joint_cache_valid ? joint_qd[j] : dJointGetHingeAngleRate(hinges[j]); }

  void drive_servos() {
    const double V = cfg.supply_voltage_v;
    if (!joint_cache_valid) read_joints();
    for (size_t j = 0; j < hinges.size(); ++j) {
      const double angle = joint_q[j];
      if (cfg.joint_stops) {
        const auto& jm = model.joints[j];
        const bool near = angle < jm.lower + kStopMargin || angle > jm.upper - kStopMargin;
        if (near) {
          dJointSetAMotorAngle(amotors[j], 0, angle);
          if (!dJointIsEnabled(amotors[j])) dJointEnable(amotors[j]);
        } else if (dJointIsEnabled(amotors[j])) {
          dJointDisable(amotors[j]);
        }
      }
      const int s = joint_servo[j];
      if (s < 0) continue;
      const double sign = model.servos[s].sign;
      // Force-based servo (mx28.hpp): no solver row, one explicit torque about the hinge axis.
      const double tau = servos[s].drive(commands[s], power, V, model.servo_from_joint(s, angle), joint_qd[j] * sign, h);
      add_joint_couple(j, sign * tau);
    }
    for (size_t i = 0; i < bodies.size(); ++i) {
      const Eigen::Vector3d& c = body_couple[i];
      if (c.x() != 0.0 || c.y() != 0.0 || c.z() != 0.0) dBodyAddTorque(bodies[i], c.x(), c.y(), c.z());
      body_couple[i].setZero();
    }
  }

  // A joint torque t about hinge j acts as +t*a on the child and -t*a on the parent. The parent's
  // reaction is routed up the tree: the part along the parent's own joint axis stays on it, the rest
  // moves to the grandparent, and so on to the trunk. This is exact: a couple perpendicular to a
  // hinge axis produces the same generalised forces on whichever of the hinge's two bodies it acts
  // (omega_child = omega_parent + qdot * a), so the motion is unchanged. It matters for the iterative
  // solver: a reaction like the hip roll's on the 27 g hip-yaw link (whose inertia about the roll
  // axis is ~1e-5 kg*m^2) would otherwise throw that link about and leave QuickStep to undo it;
  // routed, every couple lands on a body that carries inertia about its axis (armature or the trunk).
  void add_joint_couple(size_t j, double t) {
    dVector3 ax;
    dJointGetHingeAxis(hinges[j], ax);
    const Eigen::Vector3d a(ax[0], ax[1], ax[2]);
    body_couple[model.joints[j].child_link] += t * a;
    Eigen::Vector3d c = -t * a;
    int link = model.joints[j].parent_link;
    for (int pj = model.links[link].parent_joint; pj >= 0; pj = model.links[link].parent_joint) {
      dJointGetHingeAxis(hinges[pj], ax);
      const Eigen::Vector3d ap(ax[0], ax[1], ax[2]);
      const Eigen::Vector3d along = c.dot(ap) * ap;
      body_couple[link] += along;
      c -= along;
      link = model.joints[pj].parent_link;
    }
    body_couple[link] += c;  // the root takes what no hinge lets through
  }

  void read_contacts() {
    for (int f = 0; f < 2; ++f) {
      feet[f] = FootSensors{};
      foot_force[f] = 0.0;
      foot_cop_valid[f] = false;
    }
    Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
    double sum_n = 0.0;
    std::array<Eigen::Vector3d, 2> foot_sum_p{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    std::array<Eigen::Isometry3d, 2> sole;
    std::array<Eigen::Vector3d, 2> sole_half;
    for (int f = 0; f < 2; ++f) {
      const auto& sh = model.links[model.foot_link[f]].shapes[model.sole_shape[f]];
      sole[f] = link_pose(model.foot_link[f]) * sh.pose * Eigen::Translation3d(0, 0, -0.5 * sh.box_size.z());
      sole_half[f] = 0.5 * sh.box_size - Eigen::Vector3d::Constant(cfg.fsr_inset_m);
    }
    for (const auto& c : ground_contacts) {
      if (c.fb < 0) continue;
      const Eigen::Vector3d F = vec(feedback[c.fb].f1);
      const double n = std::max(0.0, F.dot(ground_normal));
      sum_n += n;
      sum_p += n * c.pos;
      for (int f = 0; f < 2; ++f) {
        if (c.link != model.foot_link[f]) continue;
        foot_force[f] += n;
        foot_sum_p[f] += n * c.pos;
        // FSR boards: the sole-normal force shared by the four corner cells with bilinear weights
        // (a plate on four load cells; keeps the total and the centre of pressure).
        const double ns = std::max(0.0, F.dot(sole[f].linear().col(2)));
        const Eigen::Vector3d local = sole[f].inverse() * c.pos;
        const double a = sole_half[f].x(), w = sole_half[f].y();
        const double u = std::clamp((local.x() + a) / (2 * a), 0.0, 1.0);
        const double v = std::clamp((local.y() + w) / (2 * w), 0.0, 1.0);
        feet[f].fsr_newton[0] += ns * u * v;              // front, left edge
        feet[f].fsr_newton[1] += ns * u * (1 - v);        // front, right edge
        feet[f].fsr_newton[2] += ns * (1 - u) * (1 - v);  // rear, right edge
        feet[f].fsr_newton[3] += ns * (1 - u) * v;        // rear, left edge
      }
    }
    for (int f = 0; f < 2; ++f) {
      auto& fs = feet[f];
      const double total = fs.fsr_newton[0] + fs.fsr_newton[1] + fs.fsr_newton[2] + fs.fsr_newton[3];
      fs.loaded = total > cfg.fsr_loaded_threshold_n;
      if (total > 1e-9) {
        const double a = sole_half[f].x(), w = sole_half[f].y();
        fs.cop_x_m = a * (fs.fsr_newton[0] + fs.fsr_newton[1] - fs.fsr_newton[2] - fs.fsr_newton[3]) / total;
        fs.cop_y_m = w * (fs.fsr_newton[0] - fs.fsr_newton[1] - fs.fsr_newton[2] + fs.fsr_newton[3]) / total;
      }
      if (foot_force[f] > 1e-9) {
        foot_cop_valid[f] = true;
        foot_cop[f] = (foot_sum_p[f] / foot_force[f]).head<2>();
      }
    }
    cop_valid = sum_n > 1e-9;
    if (cop_valid) cop = (sum_p / sum_n).head<2>();
  }

  void update_imu() {
    const dBodyID b = bodies[model.trunk_link];
    const Eigen::Isometry3d trunk = link_pose(model.trunk_link);
    const auto& af = model.frames[model.accelerometer_frame];
    const auto& gf = model.frames[model.gyro_frame];
    const Eigen::Vector3d p = trunk * af.pose.translation();
    dVector3 v;
    dBodyGetPointVel(b, p.x(), p.y(), p.z(), v);
    const Eigen::Vector3d vel = vec(v);
    const Eigen::Vector3d a = (vel - prev_point_velocity) / h;
    prev_point_velocity = vel;
    const Eigen::Matrix3d Ra = trunk.linear() * af.pose.linear();
    const Eigen::Matrix3d Rg = trunk.linear() * gf.pose.linear();
    const Eigen::Vector3d f = Ra.transpose() * (a + Eigen::Vector3d(0, 0, cfg.gravity));
    const Eigen::Vector3d w = Rg.transpose() * vec(dBodyGetAngularVel(b));
    auto alpha = [&](double fc) { return fc > 0.0 ? 1.0 - std::exp(-2.0 * M_PI * fc * h) : 1.0; };
    accel_filtered += alpha(cfg.imu.accel_lowpass_hz) * (f - accel_filtered);
    gyro_filtered += alpha(cfg.imu.gyro_lowpass_hz) * (w - gyro_filtered);
    Eigen::Vector3d fa = accel_filtered + cfg.imu.accel_bias_mps2;
    Eigen::Vector3d wg = gyro_filtered + cfg.imu.gyro_bias_rad_s;
    for (int i = 0; i < 3; ++i) {
      if (cfg.imu.accel_noise_std_mps2 > 0.0) fa[i] += cfg.imu.accel_noise_std_mps2 * normal(rng);
      if (cfg.imu.gyro_noise_std_rad_s > 0.0) wg[i] += cfg.imu.gyro_noise_std_rad_s * normal(rng);
    }
    imu.specific_force_mps2 = {fa.x(), fa.y(), fa.z()};
    imu.angular_rate_rad_s = {wg.x(), wg.y(), wg.z()};
  }

  void detect_fall() {
    if (fallen) return;
    const Eigen::Isometry3d trunk = link_pose(model.trunk_link);
    const double tilt = std::acos(std::clamp(trunk.linear().col(2).dot(ground_normal), -1.0, 1.0));
    const double height = ground_normal.dot(trunk.translation());
    if (tilt > cfg.fall.max_tilt_rad || height < cfg.fall.min_trunk_height_m) {
      fallen = true;
      fall_time = time();
      std::ostringstream d;
      d << "tilt " << tilt << " rad, trunk height " << height << " m";
      event("fall", d.str());
    }
  }

  void step() {
    apply_scenario_inputs();
    drive_servos();
    dJointGroupEmpty(contact_group);
    ground_contacts.clear();
    n_self = 0;
    dSpaceCollide2(reinterpret_cast<dGeomID>(space), ground, this, &near_callback);
    if (cfg.contact.self_collision) dSpaceCollide(space, this, &near_callback);
    // QuickStep shuffles its rows with ODE's one global generator: keep a private seed per plant so
    // that a run depends on its own config and seed only, not on other plants in the process.
    dRandSetSeed(ode_seed);
    if (cfg.solver == OdeSolver::Dantzig) dWorldStep(world, h);
    else dWorldQuickStep(world, h);
    ode_seed = dRandGetSeed();
    ++steps;
    read_joints();
    read_contacts();
    update_imu();
    detect_fall();
  }

  // Runs the start commands for `duration` with no scenario inputs, then re-centres the robot over
  // the origin and restarts the clock.
  void settle(double duration) {
    const auto saved_pushes = pushes;
    const auto saved_buttons = scen.buttons;
    pushes.clear();
    push_active.clear();
    scen.buttons.clear();
    const std::int64_t n = static_cast<std::int64_t>(std::llround(duration / h));
    for (std::int64_t i = 0; i < n; ++i) step();
    pushes = saved_pushes;
    push_active.assign(pushes.size(), false);
    scen.buttons = saved_buttons;
    std::vector<Eigen::Isometry3d> poses(bodies.size());
    for (size_t i = 0; i < bodies.size(); ++i) poses[i] = link_pose(static_cast<int>(i));
    const Eigen::Vector3d mid = 0.5 * (sole_bottom_pose(poses, 0).translation() + sole_bottom_pose(poses, 1).translation());
    Eigen::Vector3d shift(-mid.x(), -mid.y(), 0.0);
    shift -= ground_normal * ground_normal.dot(shift);  // stay on a sloped ground
    for (auto b : bodies) {
      const dReal* p = dBodyGetPosition(b);
      dBodySetPosition(b, p[0] + shift.x(), p[1] + shift.y(), p[2] + shift.z());
    }
    joint_cache_valid = false;
    if (hang) dJointSetFixed(hang);
    steps = 0;
    target_time = 0.0;
    events.clear();
    fallen = false;
    fall_time.reset();
  }

  Eigen::Isometry3d link_pose(int link) const {
    const dBodyID b = bodies[link];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = from_ode(dBodyGetRotation(b));
    T.translation() = vec(dBodyGetPosition(b)) - T.linear() * model.links[link].com;
    return T;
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
  auto impl = std::make_unique<OdePlant::Impl>();
  impl->cfg = config;
  auto& c = impl->cfg;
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
  impl->scen = c.scenario;
  for (size_t i = 0; i < impl->scen.pushes.size(); ++i) {
    const auto& p = impl->scen.pushes[i];
    if (!p.force_world_n.allFinite() || !p.point_trunk_m.allFinite() || p.start_s < 0 || !(p.duration_s > 0))
      return fail("scenario push " + std::to_string(i) + ": time/duration/force/point must be finite, duration > 0");
  }
  auto model = load_robot_model(c.urdf_path, c.servo_map_path, &err);
  if (!model) return fail(err);
  const std::string variant = !c.torso_com_variant.empty() ? c.torso_com_variant : impl->scen.torso_com_variant;
  if (!variant.empty() && !apply_torso_com_variant(*model, c.variants_path, variant, &err)) return fail(err);
  if (impl->scen.extra_trunk_mass_kg > 0.0)
    add_point_mass(*model, model->trunk_link, impl->scen.extra_trunk_mass_kg, impl->scen.extra_trunk_mass_position_m);
  impl->model = std::move(*model);
  auto& m = impl->model;
  impl->h = c.step_s;
  impl->rng.seed(c.seed);
  impl->ode_seed = static_cast<unsigned long>(c.seed);
  impl->power = impl->scen.servo_power;
  for (auto& s : impl->servos) s.set_params(c.servo);
  impl->joint_servo.assign(m.joints.size(), -1);
  for (int s = 0; s < kServoCount; ++s) impl->joint_servo[m.servos[s].joint_index] = s;
  impl->ground_normal = Eigen::AngleAxisd(impl->scen.slope_rad, impl->scen.slope_axis) * Eigen::Vector3d::UnitZ();

  impl->world = dWorldCreate();
  dWorldSetGravity(impl->world, 0, 0, -c.gravity);
  dWorldSetERP(impl->world, c.world_erp);
  dWorldSetCFM(impl->world, c.world_cfm);
  dWorldSetQuickStepNumIterations(impl->world, c.quickstep_iterations);
  dWorldSetQuickStepW(impl->world, c.quickstep_sor);
  dWorldSetContactSurfaceLayer(impl->world, c.contact.surface_layer);
  dWorldSetContactMaxCorrectingVel(impl->world, c.contact.max_correcting_vel);
  dWorldSetAutoDisableFlag(impl->world, 0);
  if (c.threads > 1) {
    impl->threading = dThreadingAllocateMultiThreadedImplementation();
    if (!impl->threading) return fail("OdePlantConfig.threads: this libode has no built-in threading");
    impl->thread_pool = dThreadingAllocateThreadPool(static_cast<unsigned>(c.threads), 0, dAllocateMaskAll, nullptr);
    if (!impl->thread_pool) return fail("OdePlantConfig.threads: could not start the ODE thread pool");
    dThreadingThreadPoolServeMultiThreadedImplementation(impl->thread_pool, impl->threading);
    dWorldSetStepIslandsProcessingMaxThreadCount(impl->world, static_cast<unsigned>(c.threads));
    dWorldSetStepThreadingImplementation(impl->world, dThreadingImplementationGetFunctions(impl->threading), impl->threading);
  }
  impl->space = dSimpleSpaceCreate(nullptr);
  dSpaceSetCleanup(impl->space, 1);
  const auto& n = impl->ground_normal;
  impl->ground = dCreatePlane(nullptr, n.x(), n.y(), n.z(), 0.0);
  dGeomSetCategoryBits(impl->ground, 1UL << 63);
  dGeomSetCollideBits(impl->ground, ~0UL);
  dGeomSetData(impl->ground, nullptr);
  impl->contact_group = dJointGroupCreate(0);
  impl->feedback.resize(512);

  impl->compute_tree_distances();
  impl->build_bodies_at_zero_pose();
  impl->place_start_pose();
  impl->pushes = impl->scen.pushes;
  impl->push_active.assign(impl->pushes.size(), false);
  if (c.hang_trunk) {
    impl->hang = dJointCreateFixed(impl->world, nullptr);
    dJointAttach(impl->hang, impl->bodies[m.trunk_link], nullptr);
    dJointSetFixed(impl->hang);
  }
  // The accelerometer starts out reading gravity (the robot is at rest).
  const Eigen::Matrix3d Ra = impl->link_pose(m.trunk_link).linear() * m.frames[m.accelerometer_frame].pose.linear();
  impl->accel_filtered = Ra.transpose() * Eigen::Vector3d(0, 0, c.gravity);
  impl->gyro_filtered.setZero();
  impl->imu.specific_force_mps2 = {impl->accel_filtered.x(), impl->accel_filtered.y(), impl->accel_filtered.z()};
  impl->imu.angular_rate_rad_s = {};
  if (c.settle_s > 0.0 && impl->scen.servo_power && impl->scen.torque_on && !c.hang_trunk) impl->settle(c.settle_s);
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
  st.position_rad = servo.quantize(m.servo_from_joint(index, impl_->hinge_angle(j)));
  st.velocity_rad_s = impl_->hinge_rate(j) * m.servos[index].sign;
  const double ts = impl_->cfg.servo.stall_torque(impl_->cfg.supply_voltage_v);
  st.load_fraction = std::clamp(servo.motor_torque() / ts, -1.0, 1.0);
  st.voltage_v = impl_->cfg.supply_voltage_v;
  st.temperature_c = 35.0;
  return st;
}

ImuState OdePlant::imu() const { return impl_->imu; }
FootSensors OdePlant::foot(Foot f) const { return impl_->feet[static_cast<int>(f)]; }
double OdePlant::supply_voltage_v() const { return impl_->cfg.supply_voltage_v; }
std::uint8_t OdePlant::buttons() const { return impl_->buttons; }

const RobotModel& OdePlant::model() const { return impl_->model; }
const OdePlantConfig& OdePlant::config() const { return impl_->cfg; }
const Scenario& OdePlant::scenario() const { return impl_->scen; }
std::int64_t OdePlant::step_count() const { return impl_->steps; }
bool OdePlant::servo_power() const { return impl_->power; }
ServoCommand OdePlant::servo_command(int index) const { return impl_->commands.at(index); }
bool OdePlant::fallen() const { return impl_->fallen; }
std::optional<double> OdePlant::fall_time_s() const { return impl_->fall_time; }
const std::vector<PlantEvent>& OdePlant::events() const { return impl_->events; }
double OdePlant::joint_angle(int j) const {
  (void)impl_->hinges.at(j);  // range check
  return impl_->hinge_angle(j);
}
double OdePlant::joint_rate(int j) const {
  (void)impl_->hinges.at(j);
  return impl_->hinge_rate(j);
}
Eigen::Isometry3d OdePlant::link_pose(int link) const { return impl_->link_pose(link); }
double OdePlant::motor_torque(int s) const { return impl_->servos.at(s).motor_torque(); }
double OdePlant::physics_wall_s() const { return impl_->physics_wall_s; }
int OdePlant::ground_contact_count() const { return static_cast<int>(impl_->ground_contacts.size()); }
int OdePlant::self_contact_count() const { return impl_->n_self; }

Eigen::Vector3d OdePlant::center_of_mass() const {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0.0;
  for (size_t i = 0; i < impl_->bodies.size(); ++i) {
    const double mi = impl_->model.links[i].mass;
    c += mi * vec(dBodyGetPosition(impl_->bodies[i]));
    m += mi;
  }
  return c / m;
}

GroundTruth OdePlant::ground_truth() const {
  GroundTruth g;
  const auto& I = *impl_;
  g.time_s = I.time();
  const Eigen::Isometry3d T = I.link_pose(I.model.trunk_link);
  g.base_position = T.translation();
  const Eigen::Matrix3d& R = T.linear();
  g.yaw = std::atan2(R(1, 0), R(0, 0));
  g.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  g.roll = std::atan2(R(2, 1), R(2, 2));
  const dBodyID b = I.bodies[I.model.trunk_link];
  dVector3 v;
  dBodyGetPointVel(b, g.base_position.x(), g.base_position.y(), g.base_position.z(), v);
  g.base_linear_velocity = vec(v);
  g.base_angular_velocity = vec(dBodyGetAngularVel(b));
  g.com = center_of_mass();
  g.cop_valid = I.cop_valid;
  g.cop = I.cop;
  g.foot_cop_valid = I.foot_cop_valid;
  g.foot_cop = I.foot_cop;
  g.foot_force_n = I.foot_force;
  g.push_force = I.current_push;
  for (int s = 0; s < kServoCount; ++s) {
    g.joint_angles[s] = I.model.servo_from_joint(s, I.hinge_angle(I.model.servos[s].joint_index));
    g.joint_torques[s] = I.servos[s].output_torque();
  }
  g.fallen = I.fallen;
  return g;
}

void OdePlant::push(const Eigen::Vector3d& force, const Eigen::Vector3d& point, double duration) {
  if (!force.allFinite() || !point.allFinite() || !(duration > 0.0)) return;
  Push p;
  p.start_s = impl_->time();
  p.duration_s = duration;
  p.force_world_n = force;
  p.point_trunk_m = point;
  impl_->pushes.push_back(p);
  impl_->push_active.push_back(false);
}

int OdePlant::lock_link_to_world(int link) {
  if (link < 0 || link >= static_cast<int>(impl_->bodies.size())) return -1;
  Impl::Lock l;
  l.joint = dJointCreateFixed(impl_->world, nullptr);
  dJointAttach(l.joint, impl_->bodies[link], nullptr);
  dJointSetFixed(l.joint);
  l.fb = std::make_unique<dJointFeedback>();
  dJointSetFeedback(l.joint, l.fb.get());
  impl_->locks.push_back(std::move(l));
  return static_cast<int>(impl_->locks.size()) - 1;
}

Eigen::Vector3d OdePlant::lock_torque(int handle) const {
  if (handle < 0 || handle >= static_cast<int>(impl_->locks.size())) return Eigen::Vector3d::Zero();
  return vec(impl_->locks[handle].fb->t1);
}

}  // namespace darwin::sim::ode
