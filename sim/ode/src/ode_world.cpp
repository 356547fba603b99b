#include "ode_world.hpp"

#include <cstdint>
#include <mutex>

namespace darwin::sim::ode {
namespace {

constexpr double kStopMargin = 0.05;  // rad: stop constraint armed this close to a joint limit
constexpr unsigned long kGroundBit = 1UL << 63;  // category bit of the ground; links use bits 0..62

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

}  // namespace

void ensure_ode_initialised() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}

// --- construction -------------------------------------------------------------------------------

OdeWorld::OdeWorld(const RobotModel& model, const OdePlantConfig& c)
    : model_(model),
      contact_(c.contact),
      servo_(c.servo),
      solver_(c.solver),
      joint_stops_(c.joint_stops),
      route_reactions_(c.route_servo_reactions),
      ode_seed_(static_cast<unsigned long>(c.seed)) {
  joint_servo_.assign(model.joints.size(), -1);
  for (int s = 0; s < kServoCount; ++s) joint_servo_[model.servos[s].joint_index] = s;
}

std::unique_ptr<OdeWorld> OdeWorld::create(const RobotModel& model, const OdePlantConfig& c,
                                           const Eigen::Vector3d& ground_normal, std::string* error) {
  std::unique_ptr<OdeWorld> w(new OdeWorld(model, c));
  w->world_ = dWorldCreate();
  dWorldSetGravity(w->world_, 0, 0, -c.gravity);
  dWorldSetERP(w->world_, c.world_erp);
  dWorldSetCFM(w->world_, c.world_cfm);
  dWorldSetQuickStepNumIterations(w->world_, c.quickstep_iterations);
  dWorldSetQuickStepW(w->world_, c.quickstep_sor);
  dWorldSetContactSurfaceLayer(w->world_, c.contact.surface_layer);
  dWorldSetContactMaxCorrectingVel(w->world_, c.contact.max_correcting_vel);
  dWorldSetAutoDisableFlag(w->world_, 0);
  if (c.threads > 1) {
    w->threading_ = dThreadingAllocateMultiThreadedImplementation();
    if (!w->threading_) {
      if (error) *error = "OdePlantConfig.threads: this libode has no built-in threading";
      return nullptr;
    }
    w->thread_pool_ = dThreadingAllocateThreadPool(static_cast<unsigned>(c.threads), 0, dAllocateMaskAll, nullptr);
    if (!w->thread_pool_) {
      if (error) *error = "OdePlantConfig.threads: could not start the ODE thread pool";
      return nullptr;
    }
    dThreadingThreadPoolServeMultiThreadedImplementation(w->thread_pool_, w->threading_);
    dWorldSetStepIslandsProcessingMaxThreadCount(w->world_, static_cast<unsigned>(c.threads));
    dWorldSetStepThreadingImplementation(w->world_, dThreadingImplementationGetFunctions(w->threading_), w->threading_);
  }
  w->space_ = dSimpleSpaceCreate(nullptr);
  dSpaceSetCleanup(w->space_, 1);
  const auto& n = ground_normal;
  w->ground_ = dCreatePlane(nullptr, n.x(), n.y(), n.z(), 0.0);
  dGeomSetCategoryBits(w->ground_, kGroundBit);
  dGeomSetCollideBits(w->ground_, ~0UL);
  dGeomSetData(w->ground_, nullptr);
  w->contact_group_ = dJointGroupCreate(0);
  w->feedback_.resize(512);
  w->compute_tree_distances();
  w->build_bodies_at_zero_pose();
  return w;
}

OdeWorld::~OdeWorld() {
  if (threading_) {
    if (world_) dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
    dThreadingImplementationShutdownProcessing(threading_);
    if (thread_pool_) {
      dThreadingThreadPoolWaitIdleState(thread_pool_);
      dThreadingFreeThreadPool(thread_pool_);
    }
    dThreadingFreeImplementation(threading_);
  }
  if (contact_group_) dJointGroupDestroy(contact_group_);
  if (space_) dSpaceDestroy(space_);  // destroys the geoms it holds
  if (ground_) dGeomDestroy(ground_);
  if (world_) dWorldDestroy(world_);  // destroys bodies and joints
}

void OdeWorld::compute_tree_distances() {
  const size_t n = model_.links.size();
  std::vector<int> parent(n, -1), depth(n, 0);
  for (const auto& j : model_.joints) parent[j.child_link] = j.parent_link;
  for (size_t i = 1; i < n; ++i) {
    int d = 0;
    for (int k = static_cast<int>(i); parent[k] >= 0; k = parent[k]) ++d;
    depth[i] = d;
  }
  tree_distance_.assign(n, std::vector<int>(n, 0));
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b) {
      int x = static_cast<int>(a), y = static_cast<int>(b), d = 0;
      while (x != y) {
        if (depth[x] >= depth[y]) x = parent[x];
        else y = parent[y];
        ++d;
      }
      tree_distance_[a][b] = d;
    }
}

void OdeWorld::build_bodies_at_zero_pose() {
  const auto zero = model_.forward_kinematics(Eigen::Isometry3d::Identity(), {});
  const size_t n = model_.links.size();
  bodies_.resize(n);
  body_couple_.assign(n, Eigen::Vector3d::Zero());
  const bool bits_ok = n < 63;  // one category bit per link, bit 63 is the ground
  for (size_t i = 0; i < n; ++i) {
    const auto& l = model_.links[i];
    dBodyID b = dBodyCreate(world_);
    dMass m;
    dMassSetZero(&m);
    Eigen::Matrix3d I = l.inertia;
    if (servo_.armature_mode == ArmatureMode::ChildInertia && l.parent_joint >= 0 && joint_servo_[l.parent_joint] >= 0) {
      const Eigen::Vector3d a = model_.joints[l.parent_joint].axis;  // joint frame = this link's frame
      I += servo_.armature * a * a.transpose();
    }
    dMassSetParameters(&m, l.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    dBodySetMass(b, &m);
    const Eigen::Vector3d p = zero[i] * l.com;
    dBodySetPosition(b, p.x(), p.y(), p.z());
    dMatrix3 R;
    to_ode(zero[i].linear(), R);
    dBodySetRotation(b, R);
    dBodySetAutoDisableFlag(b, 0);
    bodies_[i] = b;
    // Self-collision only between links far enough apart in the tree: jointed neighbours and links
    // sharing a neighbour overlap by design.
    unsigned long collide = kGroundBit;
    if (contact_.self_collision && bits_ok)
      for (size_t k = 0; k < n; ++k)
        if (tree_distance_[i][k] >= contact_.self_collision_min_tree_distance) collide |= 1UL << k;
    for (const auto& sh : l.shapes) {
      dGeomID g = nullptr;
      switch (sh.type) {
        case CollisionShape::Type::Box: g = dCreateBox(space_, sh.box_size.x(), sh.box_size.y(), sh.box_size.z()); break;
        case CollisionShape::Type::Sphere: g = dCreateSphere(space_, sh.radius); break;
        case CollisionShape::Type::Cylinder: g = dCreateCylinder(space_, sh.radius, sh.length); break;
      }
      dGeomSetBody(g, b);
      const Eigen::Vector3d off = sh.pose.translation() - l.com;  // body origin = COM, axes = link axes
      dGeomSetOffsetPosition(g, off.x(), off.y(), off.z());
      dMatrix3 GR;
      to_ode(sh.pose.linear(), GR);
      dGeomSetOffsetRotation(g, GR);
      dGeomSetCategoryBits(g, bits_ok ? (1UL << i) : ~0UL);
      dGeomSetCollideBits(g, bits_ok ? collide : ~0UL);
      dGeomSetData(g, reinterpret_cast<void*>(static_cast<std::intptr_t>(geom_link_.size())));
      geom_link_.push_back(static_cast<int>(i));
    }
  }
  // Joints, created while every body sits in the zero pose: ODE takes that as hinge angle 0.
  hinges_.resize(model_.joints.size());
  amotors_.resize(model_.joints.size());
  for (size_t j = 0; j < model_.joints.size(); ++j) {
    const auto& jm = model_.joints[j];
    const Eigen::Isometry3d& T = zero[jm.child_link];
    const Eigen::Vector3d anchor = T.translation();
    const Eigen::Vector3d axis = T.linear() * jm.axis;
    // child = body1, parent = body2: the hinge angle is the child's rotation about +axis (darwin-op-model.md §7).
    dJointID hj = dJointCreateHinge(world_, nullptr);
    dJointAttach(hj, bodies_[jm.child_link], bodies_[jm.parent_link]);
    dJointSetHingeAnchor(hj, anchor.x(), anchor.y(), anchor.z());
    dJointSetHingeAxis(hj, axis.x(), axis.y(), axis.z());
    dJointSetHingeParam(hj, dParamFMax, 0.0);
    hinges_[j] = hj;
    // Stops live on a one-axis angular motor, enabled only near a limit, so that the servo's motor
    // row on the hinge never meets ODE's "powered at a stop" explicit-force fudge.
    dJointID am = dJointCreateAMotor(world_, nullptr);
    dJointAttach(am, bodies_[jm.child_link], bodies_[jm.parent_link]);
    dJointSetAMotorMode(am, dAMotorUser);
    dJointSetAMotorNumAxes(am, 1);
    dJointSetAMotorAxis(am, 0, 1, axis.x(), axis.y(), axis.z());
    dJointSetAMotorParam(am, dParamFMax, 0.0);
    dJointSetAMotorParam(am, dParamLoStop, jm.lower);
    dJointSetAMotorParam(am, dParamHiStop, jm.upper);
    dJointSetAMotorAngle(am, 0, 0.0);
    dJointDisable(am);  // enabled only near a limit (costs no solver rows otherwise)
    amotors_[j] = am;
  }
}

// --- placing the robot --------------------------------------------------------------------------

void OdeWorld::set_link_poses_at_rest(const std::vector<Eigen::Isometry3d>& poses) {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const Eigen::Vector3d p = poses[i] * model_.links[i].com;
    dBodySetPosition(bodies_[i], p.x(), p.y(), p.z());
    dMatrix3 R;
    to_ode(poses[i].linear(), R);
    dBodySetRotation(bodies_[i], R);
    dBodySetLinearVel(bodies_[i], 0, 0, 0);
    dBodySetAngularVel(bodies_[i], 0, 0, 0);
  }
  joint_cache_valid_ = false;
}

void OdeWorld::shift_bodies(const Eigen::Vector3d& d) {
  for (auto b : bodies_) {
    const dReal* p = dBodyGetPosition(b);
    dBodySetPosition(b, p[0] + d.x(), p[1] + d.y(), p[2] + d.z());
  }
  joint_cache_valid_ = false;
  if (hang_) dJointSetFixed(hang_);
}

void OdeWorld::hang(int link) {
  hang_ = dJointCreateFixed(world_, nullptr);
  dJointAttach(hang_, bodies_[link], nullptr);
  dJointSetFixed(hang_);
}

int OdeWorld::weld_to_world(int link) {
  if (link < 0 || link >= link_count()) return -1;
  Weld w;
  w.joint = dJointCreateFixed(world_, nullptr);
  dJointAttach(w.joint, bodies_[link], nullptr);
  dJointSetFixed(w.joint);
  w.fb = std::make_unique<dJointFeedback>();
  dJointSetFeedback(w.joint, w.fb.get());
  welds_.push_back(std::move(w));
  return static_cast<int>(welds_.size()) - 1;
}

Eigen::Vector3d OdeWorld::weld_torque(int handle) const {
  if (handle < 0 || handle >= static_cast<int>(welds_.size())) return Eigen::Vector3d::Zero();
  return vec(welds_[handle].fb->t1);
}

void OdeWorld::set_kinematic(int link, bool on) {
  const dBodyID b = bodies_[link];
  if (on) {
    dBodySetKinematic(b);
    dBodySetFiniteRotationMode(b, 1);
  } else {
    dBodySetDynamic(b);  // restores the mass
    dBodySetFiniteRotationMode(b, 0);
  }
}

void OdeWorld::drive_kinematic(int link, const Eigen::Isometry3d& now, const Eigen::Isometry3d& next, double h) {
  const dBodyID b = bodies_[link];
  const Eigen::Vector3d& com = model_.links[link].com;
  const Eigen::Vector3d c0 = now * com, c1 = next * com;
  dBodySetPosition(b, c0.x(), c0.y(), c0.z());
  dMatrix3 R;
  to_ode(now.linear(), R);
  dBodySetRotation(b, R);
  const Eigen::Vector3d v = (c1 - c0) / h;
  const Eigen::AngleAxisd turn(next.linear() * now.linear().transpose());  // world frame, over the step
  const Eigen::Vector3d w = turn.axis() * (turn.angle() / h);
  dBodySetLinearVel(b, v.x(), v.y(), v.z());
  dBodySetAngularVel(b, w.x(), w.y(), w.z());
  joint_cache_valid_ = false;
}

// --- state --------------------------------------------------------------------------------------

Eigen::Isometry3d OdeWorld::link_pose(int link) const {
  const dBodyID b = bodies_[link];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = from_ode(dBodyGetRotation(b));
  T.translation() = vec(dBodyGetPosition(b)) - T.linear() * model_.links[link].com;
  return T;
}

Eigen::Vector3d OdeWorld::point_velocity(int link, const Eigen::Vector3d& p) const {
  dVector3 v;
  dBodyGetPointVel(bodies_[link], p.x(), p.y(), p.z(), v);
  return vec(v);
}

Eigen::Vector3d OdeWorld::angular_velocity(int link) const { return vec(dBodyGetAngularVel(bodies_[link])); }

Eigen::Vector3d OdeWorld::center_of_mass() const {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0.0;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const double mi = model_.links[i].mass;
    c += mi * vec(dBodyGetPosition(bodies_[i]));  // body origin = link COM
    m += mi;
  }
  return c / m;
}

void OdeWorld::read_joints() {
  joint_q_.resize(hinges_.size());
  joint_qd_.resize(hinges_.size());
  for (size_t j = 0; j < hinges_.size(); ++j) {
    joint_q_[j] = dJointGetHingeAngle(hinges_[j]);
    joint_qd_[j] = dJointGetHingeAngleRate(hinges_[j]);
  }
  joint_cache_valid_ = true;
}

void OdeWorld::refresh_joint_state() {
  if (!joint_cache_valid_) read_joints();
}

double OdeWorld::joint_angle(int j) const { return joint_cache_valid_ ? joint_q_[j] : dJointGetHingeAngle(hinges_[j]); }
double OdeWorld::joint_rate(int j) const { return joint_cache_valid_ ? joint_qd_[j] : dJointGetHingeAngleRate(hinges_[j]); }

// --- inputs of the next step --------------------------------------------------------------------

void OdeWorld::update_joint_stops() {
  if (!joint_stops_) return;
  refresh_joint_state();
  for (size_t j = 0; j < hinges_.size(); ++j) {
    const double angle = joint_q_[j];
    const auto& jm = model_.joints[j];
    const bool near = angle < jm.lower + kStopMargin || angle > jm.upper - kStopMargin;
    if (near) {
      dJointSetAMotorAngle(amotors_[j], 0, angle);
      if (!dJointIsEnabled(amotors_[j])) dJointEnable(amotors_[j]);
    } else if (dJointIsEnabled(amotors_[j])) {
      dJointDisable(amotors_[j]);
    }
  }
}

void OdeWorld::add_force_at(int link, const Eigen::Vector3d& F, const Eigen::Vector3d& at) {
  dBodyAddForceAtPos(bodies_[link], F.x(), F.y(), F.z(), at.x(), at.y(), at.z());
}

// A joint torque t about hinge j acts as +t*a on the child and -t*a on the parent. The parent's
// reaction is routed up the tree: the part along the parent's own joint axis stays on it, the rest
// moves to the grandparent, and so on to the trunk. This is exact: a couple perpendicular to a
// hinge axis produces the same generalised forces on whichever of the hinge's two bodies it acts
// (omega_child = omega_parent + qdot * a), so the motion is unchanged. It matters for the iterative
// solver: a reaction like the hip roll's on the 27 g hip-yaw link (whose inertia about the roll
// axis is ~1e-5 kg*m^2) would otherwise throw that link about and leave QuickStep to undo it;
// routed, every couple lands on a body that carries inertia about its axis (armature or the trunk).
void OdeWorld::add_joint_torque(int j, double t) {
  dVector3 ax;
  dJointGetHingeAxis(hinges_[j], ax);
  const Eigen::Vector3d a(ax[0], ax[1], ax[2]);
  body_couple_[model_.joints[j].child_link] += t * a;
  Eigen::Vector3d c = -t * a;
  int link = model_.joints[j].parent_link;
  if (!route_reactions_) {
    body_couple_[link] += c;
    return;
  }
  for (int pj = model_.links[link].parent_joint; pj >= 0; pj = model_.links[link].parent_joint) {
    dJointGetHingeAxis(hinges_[pj], ax);
    const Eigen::Vector3d ap(ax[0], ax[1], ax[2]);
    const Eigen::Vector3d along = c.dot(ap) * ap;
    body_couple_[link] += along;
    c -= along;
    link = model_.joints[pj].parent_link;
  }
  body_couple_[link] += c;  // the root takes what no hinge lets through
}

// --- the step -----------------------------------------------------------------------------------

void OdeWorld::near_callback(void* data, dGeomID o1, dGeomID o2) { static_cast<OdeWorld*>(data)->collide_pair(o1, o2); }

void OdeWorld::collide_pair(dGeomID o1, dGeomID o2) {
  const auto& k = contact_;
  const bool g1 = o1 == ground_, g2 = o2 == ground_;
  if (g1 && g2) return;
  dGeomID a = g1 ? o2 : o1, b = g1 ? o1 : o2;
  const bool with_ground = g1 || g2;
  const int la = geom_link_[reinterpret_cast<std::intptr_t>(dGeomGetData(a))];
  if (with_ground && dBodyIsKinematic(dGeomGetBody(a))) return;  // held: hands and floor, nothing to solve
  int lb = -1;
  if (!with_ground) {
    lb = geom_link_[reinterpret_cast<std::intptr_t>(dGeomGetData(b))];
    if (la == lb || tree_distance_[la][lb] < k.self_collision_min_tree_distance) return;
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
    dJointID j = dJointCreateContact(world_, contact_group_, &c[i]);
    dJointAttach(j, dGeomGetBody(a), with_ground ? nullptr : dGeomGetBody(b));
    if (with_ground) {
      int fb = -1;
      if (ground_contacts_.size() < feedback_.size()) {
        fb = static_cast<int>(ground_contacts_.size());
        dJointSetFeedback(j, &feedback_[fb]);
      }
      ground_contacts_.push_back({j, la, vec(c[i].geom.pos), fb});
    } else {
      ++n_self_;
    }
  }
}

void OdeWorld::step(double h) {
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const Eigen::Vector3d& c = body_couple_[i];
    if (c.x() != 0.0 || c.y() != 0.0 || c.z() != 0.0) dBodyAddTorque(bodies_[i], c.x(), c.y(), c.z());
    body_couple_[i].setZero();
  }
  dJointGroupEmpty(contact_group_);
  ground_contacts_.clear();
  n_self_ = 0;
  dSpaceCollide2(reinterpret_cast<dGeomID>(space_), ground_, this, &near_callback);
  if (contact_.self_collision) dSpaceCollide(space_, this, &near_callback);
  // QuickStep shuffles its rows with ODE's one global generator: keep a private seed per plant so
  // that a run depends on its own config and seed only, not on other plants in the process.
  dRandSetSeed(ode_seed_);
  if (solver_ == OdeSolver::Dantzig) dWorldStep(world_, h);
  else dWorldQuickStep(world_, h);
  ode_seed_ = dRandGetSeed();
  read_joints();
  contact_forces_.clear();
  for (const auto& c : ground_contacts_)
    if (c.fb >= 0) contact_forces_.push_back({c.link, c.pos, vec(feedback_[c.fb].f1)});
}

}  // namespace darwin::sim::ode
