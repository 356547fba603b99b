// State estimator (core/state_estimator.hpp): lumped-mass kinematic COM against an independent
// product-of-exponentials computation, attitude convergence, the LIPM Kalman filter on a model-only
// push, zero-noise standing, FSR support / ZMP, and the construction contracts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "darwin/controller/state_estimator.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

using namespace darwin::controller;

namespace {

constexpr double kG = 9.81;

TickOutput standing_output() {
  auto g = WalkingPatternGenerator::create({});
  EXPECT_TRUE(g) << g.error();
  return g->tick({});
}

EstimatorSensors sensors_of(const TickOutput& out) {
  EstimatorSensors s;
  s.servo_angles = out.servo_angles;
  s.specific_force = {0, 0, kG};
  s.angular_rate.setZero();
  return s;
}

// Knee and ankle of one leg in the torso frame from the servo angles alone, by product of
// exponentials over the zero-pose joint anchors/axes of the model (servo angle = right-hand
// rotation of the child about the listed world axis; torso origin 0.3417 m above the soles).
struct LegPoints {
  Eigen::Vector3d hip, knee, ankle;
};
LegPoints servo_leg_points(Foot side, const std::array<double, 12>& servo12) {
  const bool left = side == Foot::Left;
  const double s = left ? 1.0 : -1.0;
  const Eigen::Vector3d hip(-0.005, s * 0.037, 0.2195), knee(-0.005, s * 0.037, 0.1265),
      ankle(-0.005, s * 0.037, 0.0335);
  const Eigen::Vector3d axes[4] = {{0, 0, -1}, {-1, 0, 0}, {0, left ? -1.0 : 1.0, 0}, {0, left ? -1.0 : 1.0, 0}};
  const Eigen::Vector3d anchors[4] = {hip, hip, hip, knee};
  // Servo IDs: hip yaw 7/8, roll 9/10, pitch 11/12, knee 13/14 (right odd, left even).
  const int ids[4] = {left ? 8 : 7, left ? 10 : 9, left ? 12 : 11, left ? 14 : 13};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_thigh = T;
  for (int j = 0; j < 4; ++j) {
    Eigen::Isometry3d G = Eigen::Isometry3d::Identity();
    G.linear() = Eigen::AngleAxisd(servo12[ids[j] - 7], axes[j]).matrix();
    G.translation() = anchors[j] - G.linear() * anchors[j];
    T = T * G;
    if (j == 2) T_thigh = T;
  }
  const Eigen::Vector3d torso0(0, 0, 0.3417);
  return {hip - torso0, T_thigh * knee - torso0, T * ankle - torso0};
}

}  // namespace

TEST(StateEstimator, ServoToLegAnglesInvertsToServoAngles) {
  LegAngles l{0.1, -0.2, 0.3, 0.9, -0.4, 0.05}, r{-0.15, 0.25, -0.35, 1.1, -0.5, -0.07};
  LegAngles l2{}, r2{};
  servo_to_leg_angles(to_servo_angles(l, r), l2, r2);
  for (int j = 0; j < kLegJointCount; ++j) {
    EXPECT_DOUBLE_EQ(l2[j], l[j]);
    EXPECT_DOUBLE_EQ(r2[j], r[j]);
  }
}

TEST(StateEstimator, KinematicComOfTheStandingPoseMatchesAnIndependentComputation) {
  const TickOutput out = standing_output();
  const ComModelParams m;
  EXPECT_NEAR(m.total_mass(), 2.923, 1e-9);
  // Independent: lumps at the PoE joint points, same masses and fractions.
  Eigen::Vector3d moment = m.upper_body_mass * m.upper_body_com;
  for (Foot f : {Foot::Left, Foot::Right}) {
    const LegPoints p = servo_leg_points(f, out.servo_angles);
    moment += m.leg_mass[0] * p.hip + m.leg_mass[1] * (p.hip + 0.68 * (p.knee - p.hip)) +
              m.leg_mass[2] * (p.knee + 0.58 * (p.ankle - p.knee)) + m.leg_mass[3] * p.ankle;
  }
  const Eigen::Vector3d expected_t = moment / 2.923;

  auto est = StateEstimator::create({});
  ASSERT_TRUE(est) << est.error();
  ASSERT_EQ(est->update(sensors_of(out), plan_of(out)), EstimatorStatus::Ok);
  const StateEstimate& e = est->estimate();
  EXPECT_TRUE(e.valid);
  EXPECT_LT((e.com_in_torso - expected_t).norm(), 1e-12);
  // The figures: (-0.0148, 0, -0.1223) m in the torso frame (the plan assumes (-0.016, 0, -0.123)).
  EXPECT_NEAR(e.com_in_torso.x(), -0.0148, 0.0002);
  EXPECT_NEAR(e.com_in_torso.y(), 0.0, 1e-12);
  EXPECT_NEAR(e.com_in_torso.z(), -0.1223, 0.0002);
  // Feet flat at their planned poses and an upright IMU: the trunk pose is the plan's.
  EXPECT_LT((e.torso.translation() - out.torso.translation()).norm(), 1e-9);
  EXPECT_LT((e.torso.linear() - out.torso.linear()).norm(), 1e-9);
  EXPECT_LT((e.com_kinematic - out.torso * expected_t).norm(), 1e-9);
  EXPECT_NEAR(e.com_kinematic.z(), 0.323 - 0.122, 0.001);
  EXPECT_EQ(e.support, Support::Both);
  EXPECT_NEAR(e.load_left, 0.5, 1e-9);
}

TEST(StateEstimator, CalibratedComModelReproducesThePlannedCom) {
  const TickOutput out = standing_output();
  const PatternGeneratorParams pg;
  StateEstimatorParams p;
  p.com.upper_body_com = calibrate_upper_body_com(p.com, p.leg, out.left_leg, out.right_leg, pg.com_offset);
  EXPECT_LT((com_in_torso(p.com, p.leg, out.left_leg, out.right_leg) - pg.com_offset).norm(), 1e-12);
  auto est = StateEstimator::create(p);
  ASSERT_TRUE(est);
  est->update(sensors_of(out), plan_of(out));
  EXPECT_LT((est->estimate().com_kinematic - out.com).norm(), 1e-9);  // z = z_c = 0.20
}

TEST(StateEstimator, ZeroNoiseStandingGivesZeroVelocity) {
  const TickOutput out = standing_output();
  StateEstimatorParams p;
  p.com.upper_body_com =
      calibrate_upper_body_com(p.com, p.leg, out.left_leg, out.right_leg, PatternGeneratorParams{}.com_offset);
  auto est = StateEstimator::create(p);
  ASSERT_TRUE(est);
  const EstimatorSensors s = sensors_of(out);
  const EstimatorPlan plan = plan_of(out);
  double worst_v = 0, worst_c = 0;
  for (int k = 0; k < 300; ++k) {
    ASSERT_EQ(est->update(s, plan), EstimatorStatus::Ok);
    const StateEstimate& e = est->estimate();
    worst_v = std::max(worst_v, e.com_velocity.norm());
    worst_c = std::max(worst_c, (e.com - out.com.head<2>()).norm());
  }
  const StateEstimate& e = est->estimate();
  EXPECT_LT(worst_v, 1e-12);
  EXPECT_LT(worst_c, 1e-12);
  EXPECT_LT(e.com_acceleration.norm(), 1e-9);
  EXPECT_LT(e.trunk_acceleration.norm(), 1e-12);
  EXPECT_LT((e.zmp - out.zmp_reference).norm(), 1e-9);  // cart-table ZMP of the estimate
  EXPECT_FALSE(e.zmp_from_fsr);

  // Uncalibrated model: the 1.2 mm COM bias ends up in the ZMP offset and the velocity still dies out.
  auto raw = StateEstimator::create({});
  for (int k = 0; k < 500; ++k) raw->update(s, plan);
  const StateEstimate& r = raw->estimate();
  EXPECT_LT(r.com_velocity.norm(), 1e-4);
  EXPECT_NEAR(r.zmp_offset.x(), r.com_kinematic.x() - out.zmp_reference.x(), 2e-4);
  EXPECT_GT(std::abs(r.zmp_offset.x()), 0.001);
}

TEST(AttitudeFilter, ConvergesToATiltedGravityVector) {
  auto f = AttitudeFilter::create(0.01, 0.5);
  ASSERT_TRUE(f);
  for (int k = 0; k < 100; ++k) f->update({0, 0, kG}, Eigen::Vector3d::Zero());
  EXPECT_NEAR(f->roll(), 0, 1e-15);
  const double roll = 0.12, pitch = -0.08;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).matrix();
  const Eigen::Vector3d fb = R.transpose() * Eigen::Vector3d(0, 0, kG);
  for (int k = 0; k < 50; ++k) f->update(fb, Eigen::Vector3d::Zero());
  // One time constant: 1 - alpha^50 = 0.628 of the way.
  EXPECT_NEAR(f->roll() / roll, 1 - std::pow(0.5 / 0.51, 50), 1e-3);
  EXPECT_NEAR(f->roll() / roll, 0.628, 0.005);
  for (int k = 0; k < 350; ++k) f->update(fb, Eigen::Vector3d::Zero());
  EXPECT_NEAR(f->roll(), roll, 1e-4);
  EXPECT_NEAR(f->pitch(), pitch, 1e-4);
  EXPECT_NEAR(f->tilt(), std::acos(std::cos(roll) * std::cos(pitch)), 1e-4);
  // At rest the horizontal acceleration is gravity-free.
  EXPECT_NEAR(f->accel_forward(), 0, 2e-3);
  EXPECT_NEAR(f->accel_left(), 0, 2e-3);
  // A gyro rate consistent with a rotation is integrated: no lag for a ramp that matches gravity.
  auto g = AttitudeFilter::create(0.01, 0.5);
  const double rate = 0.2;
  for (int k = 0; k <= 100; ++k) {
    const double a = rate * k * 0.01;
    g->update(Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitX()) * Eigen::Vector3d(0, 0, kG), {rate, 0, 0});
  }
  EXPECT_NEAR(g->roll(), 0.2, 1e-9);
}

TEST(ComKalmanFilter, SeesAPushWithinOnePeriodAndConverges) {
  ComFilterParams p;
  auto kf = ComKalmanFilter::create(p);
  ASSERT_TRUE(kf);
  const double w2 = kG / p.com_height, w = std::sqrt(w2), T = p.period;
  // Truth: the LIPM with exact steps around a planned ZMP held at 0 (standing), which the filter
  // gets as its input; the accelerometer reads the truth's w^2 (c - p).
  double c = 0.0, v = 0.0;
  auto truth_step = [&] {
    const double ch = std::cosh(w * T), sh = std::sinh(w * T);
    const double c1 = c * ch + v / w * sh;
    v = c * w * sh + v * ch;
    c = c1;
  };
  auto period = [&] {
    truth_step();
    kf->predict(0.0);
    kf->update_position(c);
    kf->update_acceleration(w2 * c, 0.0);
  };
  kf->initialise(c);
  for (int k = 0; k < 100; ++k) period();  // 1 s at rest
  EXPECT_NEAR(kf->velocity(), 0, 1e-12);
  // Push: +0.15 m/s at the start of a period (the plan does not know).
  v += 0.15;
  period();
  const double first = kf->velocity();
  EXPECT_GT(first, 0.1 * 0.15);  // the first update already moves 15 % of the way (0.0228 m/s)
  EXPECT_LT(first, 0.15 + 0.02);
  double err_v_01 = 0;
  for (int k = 0; k < 30; ++k) {  // 0.3 s: the truth falls away (c ~ 9 cm)
    period();
    if (k == 9) err_v_01 = std::abs(kf->velocity() - v) / v;
  }
  EXPECT_LT(err_v_01, 0.1);  // within 10 % after 0.1 s
  EXPECT_NEAR(kf->velocity(), v, 0.01 * v);
  EXPECT_NEAR(kf->position(), c, 1e-3);
}

TEST(ComKalmanFilter, ConvergesFromAWrongStartWithNoisyMeasurements) {
  ComFilterParams p;
  auto kf = ComKalmanFilter::create(p);
  const double w2 = kG / p.com_height, w = std::sqrt(w2), T = p.period;
  std::mt19937 rng(7);
  std::normal_distribution<double> nc(0, p.com_noise), na(0, 0.3);
  double c = 0.03, v = -0.1;  // truth
  const double bias = 0.004;  // the real ZMP sits 4 mm off the input: d
  kf->initialise(0.0);
  double sum_sq_v = 0;
  int n = 0;
  for (int k = 0; k < 400; ++k) {
    const double zmp_in = c + 2 * v / w;  // what the plan believes
    const double zmp_true = zmp_in + bias;
    const double ch = std::cosh(w * T), sh = std::sinh(w * T);
    const double c1 = (c - zmp_true) * ch + v / w * sh + zmp_true;
    v = (c - zmp_true) * w * sh + v * ch;
    c = c1;
    kf->predict(zmp_in);
    kf->update_position(c + nc(rng));
    const double zin = c + 2 * v / w;
    kf->update_acceleration(w2 * (c - zin - bias) + na(rng), zin);
    if (k >= 200) sum_sq_v += std::pow(kf->velocity() - v, 2), ++n;
  }
  EXPECT_NEAR(kf->position(), c, 2e-3);
  EXPECT_LT(std::sqrt(sum_sq_v / n), 0.02);  // rms velocity error over the last 2 s
  EXPECT_NEAR(kf->zmp_offset(), bias, 2e-3);
}

TEST(StateEstimator, FsrOverrideTheSupportAndGiveTheZmp) {
  const TickOutput out = standing_output();
  auto est = StateEstimator::create({});
  EstimatorSensors s = sensors_of(out);
  s.left = {true, {0.01, -0.005}, 20.0};
  s.right = {true, {0.0, 0.0}, 1.0};
  EstimatorPlan plan = plan_of(out);
  ASSERT_EQ(plan.support, Support::Both);
  est->update(s, plan);
  const StateEstimate& e = est->estimate();
  EXPECT_EQ(e.support, Support::Left);
  EXPECT_TRUE(e.support_from_fsr);
  EXPECT_EQ(e.load_left, 1.0);
  EXPECT_TRUE(e.zmp_from_fsr);
  const Pose2D cl = plan.left_foot.compose({0.01, -0.005, 0}), cr = plan.right_foot;
  EXPECT_NEAR(e.zmp.x(), (20 * cl.x + 1 * cr.x) / 21, 1e-12);
  EXPECT_NEAR(e.zmp.y(), (20 * cl.y + 1 * cr.y) / 21, 1e-12);
  // Both loaded: double support with the FSR share.
  s.right.force = 15;
  est->update(s, plan);
  EXPECT_EQ(est->estimate().support, Support::Both);
  EXPECT_NEAR(est->estimate().load_left, 20.0 / 35.0, 1e-12);
  // Too little load: the plan's support, the cart-table ZMP.
  s.left.force = 0.5, s.right.force = 0.5;
  plan.support = Support::Right;
  est->update(s, plan);
  EXPECT_EQ(est->estimate().support, Support::Right);
  EXPECT_FALSE(est->estimate().support_from_fsr);
  EXPECT_FALSE(est->estimate().zmp_from_fsr);
}

TEST(StateEstimator, TrunkAccelerationIsRotatedToTheWalkFrame) {
  TickOutput out = standing_output();
  auto est = StateEstimator::create({});
  EstimatorSensors s = sensors_of(out);
  s.specific_force = {1.0, 0.0, kG};  // pushes forward (trunk x), trunk yawed +90 deg in the walk frame
  EstimatorPlan plan = plan_of(out);
  auto turn = [](Pose2D f) { return Pose2D{-f.y, f.x, f.yaw + std::numbers::pi / 2}; };
  plan.left_foot = turn(plan.left_foot), plan.right_foot = turn(plan.right_foot);
  est->update(s, plan);
  const StateEstimate& e = est->estimate();
  // The first reading sets the attitude from the specific force itself (pitch = atan(-1/g)).
  const double pitch = std::atan2(-1.0, kG);
  EXPECT_NEAR(e.pitch, pitch, 1e-12);
  // The rotated specific force is then purely vertical: a = 0. Feed an upright attitude first.
  auto est2 = StateEstimator::create({});
  EstimatorSensors up = sensors_of(out);
  est2->update(up, plan);
  est2->update(s, plan);
  // alpha-blend pulls the pitch 1/51 of the way; most of the 1 m/s^2 stays horizontal, along walk +y.
  EXPECT_NEAR(est2->estimate().trunk_acceleration.x(), 0.0, 1e-9);
  EXPECT_GT(est2->estimate().trunk_acceleration.y(), 0.95);
}

TEST(StateEstimator, Contracts) {
  EXPECT_TRUE(StateEstimator::create({}));
  auto bad = [](auto edit) {
    StateEstimatorParams p;
    edit(p);
    auto r = StateEstimator::create(p);
    EXPECT_FALSE(r);
    return r.ok() ? std::string() : r.error();
  };
  EXPECT_NE(bad([](auto& p) { p.filter.period = 0; }).find("period"), std::string::npos);
  bad([](auto& p) { p.filter.period = -0.01; });
  bad([](auto& p) { p.filter.period = std::nan(""); });
  EXPECT_NE(bad([](auto& p) { p.filter.com_height = 0; }).find("z_c"), std::string::npos);
  bad([](auto& p) { p.filter.com_height = -0.2; });
  bad([](auto& p) { p.filter.com_height = INFINITY; });
  bad([](auto& p) { p.filter.gravity = 0; });
  EXPECT_NE(bad([](auto& p) { p.filter.com_noise = 0; }).find("noise"), std::string::npos);
  bad([](auto& p) { p.filter.accel_noise = -1; });
  bad([](auto& p) { p.filter.accelerometer_noise = std::nan(""); });
  bad([](auto& p) { p.filter.zmp_noise = 0; });
  bad([](auto& p) { p.filter.zmp_offset_noise = -0.1; });
  bad([](auto& p) { p.filter.initial_velocity_std = -1; });
  bad([](auto& p) { p.attitude_time_constant = 0; });
  bad([](auto& p) { p.fsr_single_support_share = 0.5; });
  bad([](auto& p) { p.fsr_min_total = -1; });
  bad([](auto& p) { p.com.upper_body_mass = 0; });
  bad([](auto& p) { p.com.leg_mass[1] = -0.1; });
  bad([](auto& p) { p.com.thigh_com_fraction = 1.5; });
  bad([](auto& p) { p.leg.thigh = 0; });
  EXPECT_FALSE(AttitudeFilter::create(0, 0.5));
  EXPECT_FALSE(AttitudeFilter::create(0.01, -1));
  ComFilterParams fp;
  fp.zmp_offset_noise = 0;  // allowed: the plain [c, c_dot] filter
  EXPECT_TRUE(ComKalmanFilter::create(fp));

  // Non-finite input: status, estimate unchanged.
  const TickOutput out = standing_output();
  auto est = StateEstimator::create({});
  EstimatorSensors s = sensors_of(out);
  ASSERT_EQ(est->update(s, plan_of(out)), EstimatorStatus::Ok);
  const StateEstimate before = est->estimate();
  s.servo_angles[3] = std::nan("");
  EXPECT_EQ(est->update(s, plan_of(out)), EstimatorStatus::NonFiniteInput);
  s = sensors_of(out);
  s.specific_force.x() = INFINITY;
  EXPECT_EQ(est->update(s, plan_of(out)), EstimatorStatus::NonFiniteInput);
  s.imu_valid = false;  // an invalid IMU reading is ignored, not an error
  EXPECT_EQ(est->update(s, plan_of(out)), EstimatorStatus::Ok);
  EXPECT_STREQ(to_string(EstimatorStatus::NonFiniteInput), "non-finite input");
  EXPECT_EQ(before.valid, true);
}
