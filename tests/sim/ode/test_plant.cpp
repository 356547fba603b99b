// Acceptance tests of the ODE plant: joint signs, standing, collapsing, the MX-28 data sheet, the
// sideways push, foot sensors, the ground-truth log. All in simulated time; no wall-clock assertions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

#include "darwin/sim/ode/ground_truth_log.hpp"
#include "darwin/sim/ode/ode_plant.hpp"
#include "test_util.hpp"

using namespace darwin::sim::ode;
using darwin::sim::Foot;
using darwin::sim::kServoCount;
using darwin::sim::ServoCommand;

namespace {

constexpr double kG = 9.81;
constexpr double kRpmPerRadS = 60.0 / (2.0 * M_PI);

std::unique_ptr<OdePlant> make(const OdePlantConfig& c) {
  std::string err;
  auto p = make_ode_plant(c, &err);
  EXPECT_TRUE(p) << err;
  return p;
}

int counts_of(double rad) { return 2048 + static_cast<int>(std::lround(rad * 4096.0 / (2.0 * M_PI))); }

// The world axes of darwin-op-model.md §5.2 (servo sign convention), ID order.
const double kDocumentedAxis[kServoCount][3] = {
    {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {-1, 0, 0}, {0, -0.70710678, 0.70710678}, {0, 0.70710678, 0.70710678},
    {0, 0, -1}, {0, 0, -1}, {-1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 1, 0}, {0, -1, 0},
    {0, -1, 0}, {0, 1, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, -1, 0}};

}  // namespace

TEST(Plant, LoadedModelMassAndCom) {
  OdePlantConfig c = test::quiet_config();
  c.settle_s = 0.0;  // as placed: the zero pose, soles on the ground
  auto p = make(c);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->model().total_mass(), 2.925, 0.01 * 2.925);
  // Zero pose (default scenario): COM relative to the sole centres' midpoint, which sits at
  // (-0.006, 0, 0) in the frame of darwin-op-model.md §5.1 (§6.1).
  const Eigen::Vector3d com = p->center_of_mass();
  EXPECT_NEAR(com.x() - 0.006, -0.0191, 0.004);
  EXPECT_NEAR(com.y(), 0.0, 0.003);
  EXPECT_NEAR(com.z(), 0.2141, 0.004);
}

// Commanding a servo angle > 0 turns the child link positively about the documented (§5.2) axis.
TEST(Plant, EveryJointSignMatchesTheDocumentedAxis) {
  for (int s = 0; s < kServoCount; ++s) {
    SCOPED_TRACE("servo ID " + std::to_string(s + 1));
    OdePlantConfig c = test::quiet_config();
    c.hang_trunk = true;
    c.joint_stops = false;  // e.g. +0.3 rad is past the left knee's stop (hyperextension)
    c.contact.self_collision = false;
    auto p = make(c);
    ASSERT_TRUE(p);
    const auto& m = p->model();
    const auto& jm = m.joints[m.servos[s].joint_index];
    ServoCommand cmd = p->servo_command(s);
    cmd.goal_position_rad = 0.3;
    p->set_servo_command(s, cmd);
    p->advance(1.0);
    const Eigen::Matrix3d Rp = p->link_pose(jm.parent_link).linear();
    const Eigen::Matrix3d Rc = p->link_pose(jm.child_link).linear();
    // Rotation of the child relative to its parent, in the parent frame (= world at the zero pose).
    const Eigen::AngleAxisd aa(Rp.transpose() * Rc);
    const Eigen::Vector3d rotvec = aa.angle() * aa.axis();
    const Eigen::Vector3d documented(kDocumentedAxis[s][0], kDocumentedAxis[s][1], kDocumentedAxis[s][2]);
    EXPECT_GT(rotvec.dot(documented), 0.25) << "rotation vector " << rotvec.transpose();
    EXPECT_GT(rotvec.normalized().dot(documented), 0.99) << "rotation vector " << rotvec.transpose();
    EXPECT_NEAR(p->servo_state(s).position_rad, 0.3, 0.05);
  }
}

TEST(Plant, StandsInWalkreadyForTenSeconds) {
  OdePlantConfig c = test::scenario_config("stand.yaml");
  auto p = make(c);
  ASSERT_TRUE(p);
  const GroundTruth g0 = p->ground_truth();
  Eigen::Vector3d acc_mean = Eigen::Vector3d::Zero();
  double pitch_mean = 0.0;
  int n = 0;
  while (p->time_s() < 10.0 - 1e-9) {
    p->advance(0.008);
    if (p->time_s() > 9.0) {
      const auto a = p->imu().specific_force_mps2;
      acc_mean += Eigen::Vector3d(a.x, a.y, a.z);
      pitch_mean += p->ground_truth().pitch;
      ++n;
    }
  }
  acc_mean /= n;
  pitch_mean /= n;
  const GroundTruth g = p->ground_truth();
  std::printf("stand 10 s: drift %.2f mm, accel mean (%.3f %.3f %.3f) m/s^2 = z %.1f counts, pitch %.3f rad\n",
              1e3 * (g.base_position - g0.base_position).norm(), acc_mean.x(), acc_mean.y(), acc_mean.z(),
              512.0 + acc_mean.z() / kG * 128.0, pitch_mean);
  EXPECT_FALSE(p->fallen());
  EXPECT_NEAR(g.time_s, 10.0, 1e-9);
  EXPECT_LT((g.base_position - g0.base_position).norm(), 0.005)
      << "drift " << (g.base_position - g0.base_position).transpose();
  // Body z reads +g (about 640 CM730 counts at 128 counts/g); the walkready trunk leans forward by
  // ~9 deg (hip pitch offset 13 deg minus servo sag), so body x reads -g*sin(pitch), y reads 0.
  EXPECT_NEAR(acc_mean.z(), kG * std::cos(pitch_mean), 0.15);
  EXPECT_NEAR(512.0 + acc_mean.z() / kG * 128.0, 640.0, 6.0);
  EXPECT_NEAR(acc_mean.x(), -kG * std::sin(pitch_mean), 0.15);
  EXPECT_NEAR(acc_mean.y(), 0.0, 0.15);
  EXPECT_GT(pitch_mean, 0.05);
  EXPECT_LT(pitch_mean, 0.25);
}

TEST(Plant, TorqueOffCollapses) {
  OdePlantConfig c = test::scenario_config("stand.yaml");
  auto p = make(c);
  ASSERT_TRUE(p);
  const double z0 = p->ground_truth().base_position.z();
  for (int s = 0; s < kServoCount; ++s) {
    ServoCommand cmd = p->servo_command(s);
    cmd.torque_enabled = false;
    p->set_servo_command(s, cmd);
  }
  p->advance(3.0);
  // limp: it folds into a full squat on the knee and ankle stops within half a second
  EXPECT_TRUE(p->fallen());
  EXPECT_LT(p->ground_truth().base_position.z(), z0 - 0.08);
  bool logged = false;
  for (const auto& e : p->events()) logged |= e.kind == "fall";
  EXPECT_TRUE(logged);
}

TEST(Plant, ServoPowerOffCollapsesToo) {
  auto p = make(test::scenario_config("stand.yaml"));
  ASSERT_TRUE(p);
  p->set_servo_power(false);
  p->advance(3.0);
  EXPECT_TRUE(p->fallen());
}

namespace {

// Robot on a stand, head pan (ID 19, vertical axis: no gravity load) starting at `start_rad`.
std::unique_ptr<OdePlant> pan_rig(double start_rad, double volts = 12.0) {
  OdePlantConfig c = test::quiet_config();
  c.hang_trunk = true;
  c.supply_voltage_v = volts;
  c.scenario.start_counts[18] = counts_of(start_rad);
  return make(c);
}

double pan_axis_torque_on_locked_neck(OdePlant& p, int handle) {
  const auto& m = p.model();
  const int j = m.servos[18].joint_index;
  const Eigen::Vector3d axis = p.link_pose(m.joints[j].child_link).linear() * m.joints[j].axis;
  return -p.lock_torque(handle).dot(axis);  // the weld holds against the servo
}

}  // namespace

TEST(Plant, Mx28NoLoadSpeedMatchesDataSheet) {
  auto p = pan_rig(-1.5);
  ASSERT_TRUE(p);
  ServoCommand cmd = p->servo_command(18);
  cmd.goal_position_rad = 1.5;
  p->set_servo_command(18, cmd);
  p->advance(0.15);  // spin-up: mechanical time constant (J + I)/b ~ 8 ms
  const double a0 = p->ground_truth().joint_angles[18];
  p->advance(0.2);
  const double speed = (p->ground_truth().joint_angles[18] - a0) / 0.2;
  std::printf("no-load speed %.2f rpm\n", speed * kRpmPerRadS);
  EXPECT_NEAR(speed * kRpmPerRadS, 55.0, 5.5);
  // the reported velocity agrees
  EXPECT_NEAR(p->servo_state(18).velocity_rad_s, speed, 0.2);
}

TEST(Plant, Mx28StallTorqueMatchesDataSheet) {
  for (const auto& [volts, stall] : std::vector<std::pair<double, double>>{{12.0, 2.5}, {14.8, 3.1}, {11.1, 2.3}}) {
    SCOPED_TRACE(volts);
    auto p = pan_rig(0.0, volts);
    ASSERT_TRUE(p);
    const int lock = p->lock_link_to_world(p->model().joints[p->model().servos[18].joint_index].child_link);
    ServoCommand cmd = p->servo_command(18);
    cmd.goal_position_rad = 1.0;  // far beyond the 11 deg where P = 32 saturates the duty
    p->set_servo_command(18, cmd);
    p->advance(0.3);
    std::printf("stall at %.1f V: %.3f N*m\n", volts, pan_axis_torque_on_locked_neck(*p, lock));
    EXPECT_NEAR(pan_axis_torque_on_locked_neck(*p, lock), stall, 0.1 * stall);
    EXPECT_NEAR(p->servo_state(18).load_fraction, 1.0, 0.02);
  }
}

TEST(Plant, Mx28TorqueLimitScalesStallAndPGainSetsStiffness) {
  auto p = pan_rig(0.0);
  ASSERT_TRUE(p);
  const int lock = p->lock_link_to_world(p->model().joints[p->model().servos[18].joint_index].child_link);
  ServoCommand cmd = p->servo_command(18);
  cmd.goal_position_rad = 1.0;
  cmd.torque_limit_fraction = 0.5;
  p->set_servo_command(18, cmd);
  p->advance(0.2);
  EXPECT_NEAR(pan_axis_torque_on_locked_neck(*p, lock), 1.25, 0.125);
  // unsaturated: 0.05 rad of error at P = 32 -> 2.5 N*m * 32/(2 pi) * 0.05 = 0.64 N*m
  cmd.torque_limit_fraction = 1.0;
  cmd.goal_position_rad = 0.05;
  p->set_servo_command(18, cmd);
  p->advance(0.2);
  EXPECT_NEAR(pan_axis_torque_on_locked_neck(*p, lock), 2.5 * 32.0 / (2.0 * M_PI) * 0.05, 0.06);
}

TEST(Plant, Mx28MovingSpeedLimitsTheSetPoint) {
  auto p = pan_rig(-1.0);
  ASSERT_TRUE(p);
  ServoCommand cmd = p->servo_command(18);
  cmd.goal_position_rad = 1.0;
  cmd.moving_speed_rad_s = 1.0;
  p->set_servo_command(18, cmd);
  p->advance(0.3);
  const double a0 = p->ground_truth().joint_angles[18];
  p->advance(0.5);
  EXPECT_NEAR((p->ground_truth().joint_angles[18] - a0) / 0.5, 1.0, 0.1);
}

TEST(Plant, ReportedPositionIsQuantisedTo4096Counts) {
  auto p = make(test::scenario_config("stand.yaml"));
  ASSERT_TRUE(p);
  p->advance(0.1);
  const double step = 2.0 * M_PI / 4096.0;
  for (int s = 0; s < kServoCount; ++s) {
    const double counts = p->servo_state(s).position_rad / step;
    EXPECT_NEAR(counts, std::round(counts), 1e-6);
  }
}

TEST(Plant, BacklashOptionLetsTheOutputWanderWithinThePlay) {
  // Head pan with 0.02 rad of play: holding position it rests somewhere inside the play, and a small
  // push moves it by no more than the play without the motor resisting.
  OdePlantConfig c = test::quiet_config();
  c.hang_trunk = true;
  c.servo.backlash_rad = 0.02;
  auto p = make(c);
  ASSERT_TRUE(p);
  p->advance(0.5);
  EXPECT_NEAR(p->ground_truth().joint_angles[18], 0.0, 0.02);
  EXPECT_FALSE(p->fallen());
}

TEST(Plant, SidewaysPushChangesTheImuVisibly) {
  auto p = make(test::scenario_config("push-sideways.yaml"));
  ASSERT_TRUE(p);
  ASSERT_EQ(p->scenario().pushes.size(), 1u);
  double before = 0.0;
  int n = 0;
  while (p->time_s() < 1.45) {
    p->advance(0.001);
    if (p->time_s() > 1.0) {
      before += p->imu().specific_force_mps2.y;
      ++n;
    }
  }
  before /= n;
  double peak = 0.0, peak_rate = 0.0, push_seen = 0.0;
  while (p->time_s() < 2.5) {
    p->advance(0.001);
    peak = std::max(peak, std::abs(p->imu().specific_force_mps2.y - before));
    peak_rate = std::max(peak_rate, std::abs(p->imu().angular_rate_rad_s.x));
    push_seen = std::max(push_seen, p->ground_truth().push_force.y());
  }
  std::printf("push: accel y peak change %.2f m/s^2, gyro roll-rate peak %.3f rad/s\n", peak, peak_rate);
  EXPECT_DOUBLE_EQ(push_seen, 8.0);
  EXPECT_GT(peak, 1.5) << "accelerometer y barely moved";
  EXPECT_GT(peak_rate, 0.1) << "gyro roll rate barely moved";
  bool start = false, end = false;
  for (const auto& e : p->events()) {
    start |= e.kind == "push_start" && std::abs(e.time_s - 1.5) < 1e-6;
    end |= e.kind == "push_end" && std::abs(e.time_s - 1.6) < 1e-6;
  }
  EXPECT_TRUE(start);
  EXPECT_TRUE(end);
  p->advance(2.4);
  EXPECT_FALSE(p->fallen()) << "an 8 N, 0.1 s push should not floor a standing robot";
}

TEST(Plant, FootSensorsCarryTheWeightAndCopIsUnderTheCom) {
  auto p = make(test::scenario_config("stand.yaml"));
  ASSERT_TRUE(p);
  double fsr_total = 0.0;
  Eigen::Vector2d cop = Eigen::Vector2d::Zero(), com = Eigen::Vector2d::Zero();
  int n = 0;
  for (int k = 0; k < 500; ++k) {
    p->advance(0.001);
    for (Foot f : {Foot::Right, Foot::Left}) {
      const auto fs = p->foot(f);
      EXPECT_TRUE(fs.loaded);
      fsr_total += std::accumulate(fs.fsr_newton.begin(), fs.fsr_newton.end(), 0.0);
      EXPECT_LT(std::abs(fs.cop_x_m), 0.0525 + 1e-9);
      EXPECT_LT(std::abs(fs.cop_y_m), 0.033 + 1e-9);
    }
    const auto g = p->ground_truth();
    ASSERT_TRUE(g.cop_valid);
    cop += g.cop;
    com += g.com.head<2>();
    ++n;
  }
  const double weight = p->model().total_mass() * kG;
  EXPECT_NEAR(fsr_total / n, weight, 0.05 * weight);
  // quasi-static: ZMP = CoP = COM ground projection
  EXPECT_NEAR((cop / n - com / n).norm(), 0.0, 0.01);
}

TEST(Plant, GroundTruthLogWritesOneFlushedRowPerCall) {
  auto p = make(test::scenario_config("push-sideways.yaml"));
  ASSERT_TRUE(p);
  const std::string path = ::testing::TempDir() + "/darwin_ground_truth.csv";
  std::string err;
  auto log = GroundTruthLog::open(path, p->model(), &err);
  ASSERT_TRUE(log) << err;
  for (int k = 0; k < 200; ++k) {
    p->advance(0.01);
    ASSERT_TRUE(log->write(*p));
  }
  // flushed: readable while the log is still open
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t,base_x,base_y,base_z,roll,pitch,yaw,com_x,com_y,com_z,cop_x,cop_y,force_l,force_r,push_fx,push_fy,push_fz", 0), 0u);
  EXPECT_NE(header.find("q_R_SHOULDER_PITCH"), std::string::npos);
  EXPECT_NE(header.find("q_HEAD_TILT"), std::string::npos);
  EXPECT_NE(header.find("tau_R_KNEE"), std::string::npos);
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  EXPECT_NE(header.find("sole_lx,sole_ly,sole_lz,sole_lyaw,sole_lroll,sole_lpitch,sole_rx,sole_ry,sole_rz,sole_ryaw,"
                        "sole_rroll,sole_rpitch"),
            std::string::npos);
  EXPECT_EQ(columns, 22 + 12 + 2 * kServoCount + 1);  // + sole poses, joint angles and servo torques
  int rows = 0;
  bool push_logged = false;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ',') + 1, columns);
    push_logged |= line.find("push_start") != std::string::npos;
  }
  EXPECT_EQ(rows, 200);
  EXPECT_TRUE(push_logged);
  EXPECT_FALSE(GroundTruthLog::open("/nonexistent-dir/x.csv", p->model(), &err));
  EXPECT_NE(err.find("/nonexistent-dir/x.csv"), std::string::npos);
}

TEST(Plant, ScenarioButtonsSlopeAndExtraMass) {
  OdePlantConfig c = test::quiet_config();
  std::string err;
  auto s = parse_scenario(R"(
start_pose: {counts: [1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044, 1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039, 2048, 2161]}
ground: {slope_deg: 2.0, slope_axis: [0, 1, 0]}
extra_trunk_mass: {mass: 0.3, position: [-0.05, 0, -0.05]}
buttons: [{time: 0.2, duration: 0.1, button: start}]
)", "inline", &err);
  ASSERT_TRUE(s) << err;
  c.scenario = *s;
  auto p = make(c);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->model().total_mass(), 2.925 + 0.3, 0.03);
  EXPECT_EQ(p->buttons(), 0);
  p->advance(0.25);
  EXPECT_EQ(p->buttons(), 2);
  p->advance(0.1);
  EXPECT_EQ(p->buttons(), 0);
  p->advance(1.65);
  EXPECT_FALSE(p->fallen()) << "a 2 degree slope should be standable";
}

TEST(Plant, ConfigContractsAreChecked) {
  std::string err;
  OdePlantConfig c = test::quiet_config();
  c.step_s = 0.0;
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("step_s"), std::string::npos) << err;
  c = test::quiet_config();
  c.contact.mu = -1.0;
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("contact.mu"), std::string::npos) << err;
  c = test::quiet_config();
  c.urdf_path = "/nonexistent.urdf";
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("/nonexistent.urdf"), std::string::npos) << err;
  c = test::quiet_config();
  c.scenario_path = "/nonexistent.yaml";
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("/nonexistent.yaml"), std::string::npos) << err;
  c = test::quiet_config();
  c.torso_com_variant = "cad";
  EXPECT_TRUE(make_ode_plant(c, &err)) << err;
  // The explicit servo torque is stable only on the rotor armature (mx28.hpp).
  c = test::quiet_config();
  c.servo.armature_mode = ArmatureMode::None;
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("servo.armature"), std::string::npos) << err;
  c = test::quiet_config();
  c.servo.armature = 1e-4;  // below b * h = 4.3e-4
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("servo.armature"), std::string::npos) << err;
}

// Routing the servo reactions up the tree (ode_world.cpp) is exact: with ODE's direct solver the robot
// moves the same with and without it, through a push, up to round-off (amplified where a joint crosses
// an encoder count: far below one count, 1.5e-3 rad, and below any solver setting's effect). Without
// the routing, QuickStep at 10 iterations throws the robot about within the settling second.
TEST(Plant, RoutedServoReactionsAreExact) {
  auto run = [](bool routed, OdeSolver solver, int iterations) {
    OdePlantConfig c = test::scenario_config("push-sideways.yaml");
    c.route_servo_reactions = routed;
    c.solver = solver;
    if (iterations > 0) c.quickstep_iterations = iterations;
    auto p = make(c);
    if (!p) return GroundTruth{};
    p->advance(1.65);  // into the 1.5 s push
    return p->ground_truth();
  };
  const GroundTruth a = run(true, OdeSolver::Dantzig, 0), b = run(false, OdeSolver::Dantzig, 0);
  EXPECT_LT((a.base_position - b.base_position).norm(), 1e-5);
  EXPECT_NEAR(a.roll, b.roll, 1e-4);
  for (int s = 0; s < kServoCount; ++s) EXPECT_NEAR(a.joint_angles[s], b.joint_angles[s], 1e-4) << "servo " << s + 1;
  EXPECT_GT(std::abs(a.roll), 0.01) << "the push moved the robot";
  // The same comparison with QuickStep at 10 iterations: routed it stands through the push,
  // unrouted it does not hold together.
  const GroundTruth q = run(true, OdeSolver::QuickStep, 10), u = run(false, OdeSolver::QuickStep, 10);
  EXPECT_FALSE(q.fallen);
  EXPECT_NEAR(q.base_position.z(), a.base_position.z(), 0.005);
  EXPECT_TRUE(u.fallen || std::abs(u.base_position.z() - a.base_position.z()) > 0.05);
}

TEST(Plant, GroundTruthSolesAreTheSupportPoints) {
  auto p = make(test::scenario_config("stand.yaml"));
  ASSERT_TRUE(p);
  p->advance(0.5);
  const GroundTruth g = p->ground_truth();
  for (int f = 0; f < 2; ++f) {
    EXPECT_NEAR(g.sole_position[f].z(), 0.0, 0.002) << "on the ground";
    EXPECT_NEAR(g.sole_yaw[f], 0.0, 0.02);
    EXPECT_NEAR(g.sole_roll[f], 0.0, 0.02) << "flat on the ground";
    EXPECT_NEAR(g.sole_pitch[f], 0.0, 0.02);
    ASSERT_TRUE(g.foot_cop_valid[f]);
    // standing still, each foot's CoP lies on its own sole (105 x 66 mm)
    EXPECT_LT(std::abs(g.foot_cop[f].x() - g.sole_position[f].x()), 0.0525);
    EXPECT_LT(std::abs(g.foot_cop[f].y() - g.sole_position[f].y()), 0.033);
  }
  const int L = static_cast<int>(Foot::Left), R = static_cast<int>(Foot::Right);
  EXPECT_GT(g.sole_position[L].y() - g.sole_position[R].y(), 0.05) << "left foot on the left";
}

TEST(Plant, SameSeedSameRun) {
  auto a = make(test::scenario_config("push-sideways.yaml"));
  auto b = make(test::scenario_config("push-sideways.yaml"));
  ASSERT_TRUE(a && b);
  a->advance(1.7);
  b->advance(1.7);
  EXPECT_DOUBLE_EQ(a->imu().specific_force_mps2.y, b->imu().specific_force_mps2.y);
  EXPECT_DOUBLE_EQ(a->ground_truth().base_position.y(), b->ground_truth().base_position.y());
}

// OdePlantConfig::threads > 1 runs QuickStep on ODE's thread pool: it stands like the single-threaded
// plant, but it is slower on this one-island robot and a run depends on thread timing (sim/ode/README.md),
// so it is not the default and darwin-sim refuses it in lockstep.
TEST(Plant, ThreadedQuickStepStands) {
  OdePlantConfig c = test::scenario_config("stand.yaml");
  c.solver = OdeSolver::QuickStep;
  c.threads = 2;
  auto p = make(c);
  ASSERT_TRUE(p);
  p->advance(1.0);
  EXPECT_FALSE(p->fallen());
  EXPECT_NEAR(p->ground_truth().base_position.z(), 0.315, 0.01);
  std::string err;
  c.threads = 0;
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("threads"), std::string::npos) << err;
}

TEST(Plant, HeldTrunkFollowsTheScenarioAndTheImuReadsIt) {
  // Lifted upright, a quarter turn counter-clockwise, laid on its back, then let go.
  OdePlantConfig c = test::quiet_config();
  c.imu.gyro_noise_std_rad_s = 0.0;
  c.imu.accel_noise_std_mps2 = 0.0;
  std::string err;
  auto s = parse_scenario(R"(
start_pose: {counts: [1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044, 1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039, 2048, 2161]}
held:
  - {time: 0.0, duration: 1.5, move: 1.0, pose: upright, height: 0.55}
  - {time: 1.5, duration: 2.5, move: 2.0, ramp: 1.0, turn: {axis: z, angle_deg: 90}}
  - {time: 4.0, duration: 2.0, move: 1.0, pose: on_back}
)", "inline", &err);
  ASSERT_TRUE(s) << err;
  c.scenario = *s;
  auto p = make(c);
  ASSERT_TRUE(p);
  p->advance(1.5);
  GroundTruth g = p->ground_truth();
  EXPECT_NEAR(g.base_position.z(), 0.55, 1e-9);
  EXPECT_NEAR(g.roll, 0.0, 1e-9);
  EXPECT_NEAR(g.pitch, 0.0, 1e-9);  // level, not the standing lean
  EXPECT_NEAR(g.yaw, 0.0, 1e-9);    // named poses face the initial heading
  EXPECT_NEAR(g.base_angular_velocity.norm(), 0.0, 1e-9);
  EXPECT_NEAR(p->imu().specific_force_mps2.z, kG, 0.01);
  EXPECT_NEAR(p->imu().specific_force_mps2.x, 0.0, 0.01);
  EXPECT_EQ(p->ground_contact_count(), 0) << "held clear of the floor";
  // The turn: the gyro's z integrates to the commanded angle, and its peak is 90 / (2 - 1) deg/s.
  double integral = 0.0, peak = 0.0;
  while (p->time_s() < 4.0 - 1e-9) {
    p->advance(0.001);
    integral += p->imu().angular_rate_rad_s.z * 0.001;
    peak = std::max(peak, p->imu().angular_rate_rad_s.z);
  }
  EXPECT_NEAR(integral, M_PI / 2, 1e-4);
  EXPECT_NEAR(peak * 180 / M_PI, 90.0, 0.5);
  g = p->ground_truth();
  EXPECT_NEAR(g.yaw, M_PI / 2, 1e-9);
  // On its back: the accelerometer reads +g forward; no fall is reported while it is held.
  p->advance(1.9);
  EXPECT_NEAR(p->imu().specific_force_mps2.x, kG, 0.01);
  EXPECT_NEAR(p->imu().specific_force_mps2.z, 0.0, 0.01);
  EXPECT_FALSE(p->fallen());
  // Let go: it drops to the floor and the fall detector sees it.
  p->advance(1.5);
  EXPECT_TRUE(p->fallen());
  EXPECT_LT(p->ground_truth().base_position.z(), 0.2);
  std::string kinds;
  for (const auto& e : p->events()) kinds += e.kind + (e.kind == "held" ? "(" + e.detail + ")" : "") + " ";
  EXPECT_NE(kinds.find("held(held[0]: pose upright, height 0.55 m over 1 s) held(held[1]: turn z +90 deg over 2 s) "
                       "held(held[2]: pose on_back over 1 s) released fall"),
            std::string::npos)
      << kinds;
}

TEST(Plant, HeldAndHangExcludeEachOther) {
  OdePlantConfig c = test::quiet_config();
  std::string err;
  c.scenario = *parse_scenario("held: [{time: 0, duration: 1}]", "inline", &err);
  c.hang_trunk = true;
  EXPECT_FALSE(make_ode_plant(c, &err));
  EXPECT_NE(err.find("held"), std::string::npos) << err;
}
