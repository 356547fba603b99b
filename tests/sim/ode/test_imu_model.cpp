// The IMU model alone (no ODE): gravity, body frames, the 50 Hz first-order low-pass, biases, noise.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "darwin/sim/ode/imu_model.hpp"

using namespace darwin::sim::ode;

namespace {

constexpr double kG = 9.81;
constexpr double kH = 0.001;

ImuParams quiet() {
  ImuParams p;
  p.accel_noise_std_mps2 = 0.0;
  p.gyro_noise_std_rad_s = 0.0;
  return p;
}

ImuModel make(const ImuParams& p, std::uint64_t seed = 1) {
  return ImuModel(p, Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), kG, kH, seed);
}

Eigen::Vector3d accel(const ImuModel& m) {
  const auto& f = m.state().specific_force_mps2;
  return {f.x, f.y, f.z};
}
Eigen::Vector3d gyro(const ImuModel& m) {
  const auto& w = m.state().angular_rate_rad_s;
  return {w.x, w.y, w.z};
}

double std_dev(const std::vector<double>& x) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= x.size();
  double s = 0.0;
  for (double v : x) s += (v - mean) * (v - mean);
  return std::sqrt(s / (x.size() - 1));
}

}  // namespace

TEST(ImuModel, AtRestUprightReadsPlusGOnZ) {
  ImuModel m = make(quiet());
  m.reset_at_rest(Eigen::Matrix3d::Identity());
  EXPECT_EQ(accel(m), Eigen::Vector3d(0, 0, kG));
  for (int i = 0; i < 100; ++i) m.update(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  EXPECT_EQ(accel(m), Eigen::Vector3d(0, 0, kG));
  EXPECT_EQ(gyro(m), Eigen::Vector3d::Zero());
}

TEST(ImuModel, LeaningForwardReadsGravityOnMinusX) {
  // Trunk pitched 0.153 rad nose down (walkready after settling): x = -g sin, z = g cos.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.153, Eigen::Vector3d::UnitY()).toRotationMatrix();
  ImuModel m = make(quiet());
  m.reset_at_rest(R);
  EXPECT_NEAR(accel(m).x(), -kG * std::sin(0.153), 1e-12);
  EXPECT_NEAR(accel(m).x(), -1.495, 0.001);
  EXPECT_NEAR(accel(m).z(), kG * std::cos(0.153), 1e-12);
  for (int i = 0; i < 50; ++i) m.update(Eigen::Vector3d::Zero(), R, Eigen::Vector3d::Zero());
  EXPECT_NEAR(accel(m).x(), -kG * std::sin(0.153), 1e-12);
  EXPECT_NEAR(accel(m).y(), 0.0, 1e-12);
}

TEST(ImuModel, ConstantAccelerationGivesTheFirstOrderStepResponse) {
  // v = a t along x from rest: the finite difference sees a from the first step; the 50 Hz filter
  // reaches a (1 - exp(-2 pi fc t)) at t = n h (the exact discretisation of the first-order lag).
  const double a = 2.0;
  ImuModel m = make(quiet());
  m.reset_at_rest(Eigen::Matrix3d::Identity());
  const double alpha = ImuModel::lowpass_alpha(50.0, kH);
  EXPECT_NEAR(alpha, 0.2696, 1e-4);
  for (int n = 1; n <= 40; ++n) {
    m.update(Eigen::Vector3d(a * n * kH, 0, 0), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    const double expected = a * (1.0 - std::exp(-2.0 * M_PI * 50.0 * n * kH));
    ASSERT_NEAR(accel(m).x(), expected, 1e-9) << "step " << n;
    ASSERT_NEAR(accel(m).z(), kG, 1e-12);
  }
  EXPECT_NEAR(accel(m).x(), 2.0 * (1.0 - std::exp(-M_PI * 4.0)), 1e-9);  // 40 ms = 12.6 time constants
  EXPECT_GT(accel(m).x(), 1.99999);
}

TEST(ImuModel, CutoffZeroIsNoFilter) {
  ImuParams p = quiet();
  p.accel_lowpass_hz = 0.0;
  p.gyro_lowpass_hz = 0.0;
  EXPECT_EQ(ImuModel::lowpass_alpha(0.0, kH), 1.0);
  ImuModel m = make(p);
  m.reset_at_rest(Eigen::Matrix3d::Identity());
  m.update(Eigen::Vector3d(0, 0, 3.0 * kH), Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.7));
  EXPECT_NEAR(accel(m).z(), kG + 3.0, 1e-9);  // accelerating upwards reads more than g
  EXPECT_NEAR(gyro(m).z(), 0.7, 1e-15);
}

TEST(ImuModel, RatesAndForcesAreInTheBodyFrame) {
  ImuParams p = quiet();
  p.gyro_lowpass_hz = 0.0;
  ImuModel m = make(p);
  // Trunk yawed +90 deg: world +x is the body's -y.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.reset_at_rest(R);
  m.update(Eigen::Vector3d::Zero(), R, Eigen::Vector3d(1.0, 0, 0));
  EXPECT_NEAR(gyro(m).x(), 0.0, 1e-12);
  EXPECT_NEAR(gyro(m).y(), -1.0, 1e-12);
  EXPECT_NEAR(gyro(m).z(), 0.0, 1e-12);
}

TEST(ImuModel, SensorMountingRotatesTheReading) {
  // An accelerometer mounted upside down (180 deg about x) reads -g on its z.
  const Eigen::Matrix3d flipped = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  ImuModel m(quiet(), flipped, Eigen::Matrix3d::Identity(), kG, kH, 1);
  m.reset_at_rest(Eigen::Matrix3d::Identity());
  EXPECT_NEAR(accel(m).z(), -kG, 1e-12);
}

TEST(ImuModel, BiasesAdd) {
  ImuParams p = quiet();
  p.accel_bias_mps2 = Eigen::Vector3d(0.1, -0.2, 0.05);
  p.gyro_bias_rad_s = Eigen::Vector3d(0.01, 0.0, -0.02);
  ImuModel m = make(p);
  m.reset_at_rest(Eigen::Matrix3d::Identity());
  m.update(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(accel(m).x(), 0.1);
  EXPECT_DOUBLE_EQ(accel(m).y(), -0.2);
  EXPECT_DOUBLE_EQ(accel(m).z(), kG + 0.05);
  EXPECT_DOUBLE_EQ(gyro(m).x(), 0.01);
  EXPECT_DOUBLE_EQ(gyro(m).y(), 0.0);
  EXPECT_DOUBLE_EQ(gyro(m).z(), -0.02);
  // The bias is on the output, not inside the filter: it does not grow.
  for (int i = 0; i < 100; ++i) m.update(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(accel(m).x(), 0.1);
  EXPECT_EQ(m.filtered_specific_force(), Eigen::Vector3d(0, 0, kG));
}

TEST(ImuModel, NoiseHasTheConfiguredSigmaAndIsWhite) {
  ImuParams p;  // defaults: 0.02 m/s^2, 0.004 rad/s
  ImuModel m = make(p, 42);
  m.reset_at_rest(Eigen::Matrix3d::Identity());
  const int n = 20000;
  std::vector<double> ax, az, gy;
  double lag1 = 0.0, prev = 0.0;
  for (int i = 0; i < n; ++i) {
    m.update(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    ax.push_back(accel(m).x());
    az.push_back(accel(m).z() - kG);
    gy.push_back(gyro(m).y());
    lag1 += ax.back() * prev;
    prev = ax.back();
  }
  // sigma of a 20000-sample estimate: 0.5 % relative; 3 % is far outside chance.
  EXPECT_NEAR(std_dev(ax), 0.02, 0.03 * 0.02);
  EXPECT_NEAR(std_dev(az), 0.02, 0.03 * 0.02);
  EXPECT_NEAR(std_dev(gy), 0.004, 0.03 * 0.004);
  // Added after the low-pass: successive readings are uncorrelated (a filtered noise would be ~0.73).
  EXPECT_NEAR(lag1 / (n * 0.02 * 0.02), 0.0, 0.05);
}

TEST(ImuModel, SameSeedSameNoiseOtherSeedOther) {
  ImuModel a = make(ImuParams{}, 7), b = make(ImuParams{}, 7), c = make(ImuParams{}, 8);
  for (ImuModel* m : {&a, &b, &c}) m->reset_at_rest(Eigen::Matrix3d::Identity());
  for (int i = 0; i < 10; ++i)
    for (ImuModel* m : {&a, &b, &c}) m->update(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  EXPECT_EQ(accel(a), accel(b));
  EXPECT_EQ(gyro(a), gyro(b));
  EXPECT_NE(accel(a), accel(c));
}

TEST(ImuModel, ZeroSigmaDrawsNothing) {
  // Gyro noise off: the accelerometer gets the draws it would get alone, in order (the draw order
  // is part of a seeded run's identity).
  ImuParams only_accel;
  only_accel.gyro_noise_std_rad_s = 0.0;
  ImuModel m = make(only_accel, 3);
  m.reset_at_rest(Eigen::Matrix3d::Identity());
  m.update(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double x = 0.02 * normal(rng), y = 0.02 * normal(rng), z = 0.02 * normal(rng);
  EXPECT_DOUBLE_EQ(accel(m).x(), x);
  EXPECT_DOUBLE_EQ(accel(m).y(), y);
  EXPECT_DOUBLE_EQ(accel(m).z(), kG + z);
  EXPECT_EQ(gyro(m), Eigen::Vector3d::Zero());
}
