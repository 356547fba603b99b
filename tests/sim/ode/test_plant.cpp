#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "darwin/sim/ode/ode_plant.hpp"
#include "test_util.hpp"

using namespace darwin::sim::ode;

static void run(const char* label, OdePlantConfig c) {
  std::string err;
  auto p = make_ode_plant(c, &err);
  ASSERT_TRUE(p) << err;
  auto g0 = p->ground_truth();
  double acc_var = 0, rate_rms = 0; int n = 0;
  double fmin = 1e9, fmax = 0;
  for (int k = 0; k < 5000; ++k) {
    p->advance(0.001);
    if (k < 2000) continue;
    auto imu = p->imu();
    acc_var += std::pow(imu.specific_force_mps2.z - 9.81, 2);
    for (int s = 0; s < 20; ++s) rate_rms += std::pow(p->servo_state(s).velocity_rad_s, 2);
    auto g = p->ground_truth();
    fmin = std::min(fmin, g.foot_force_n[0]); fmax = std::max(fmax, g.foot_force_n[0]);
    ++n;
  }
  auto g = p->ground_truth();
  const auto& m = p->model();
  Eigen::Isometry3d fr = p->link_pose(m.foot_link[0]);
  std::cout << label << ": pitch0 " << g0.pitch << " pitch " << g.pitch << " dbase " << (g.base_position - g0.base_position).transpose()
            << " accz_rms " << std::sqrt(acc_var / n) << " rate_rms " << std::sqrt(rate_rms / n / 20) << " Fr " << fmin << ".." << fmax
            << " footR z-axis " << fr.linear().col(2).transpose() << "\n";
  for (int s = 10; s < 18; ++s) std::cout << "  s" << s + 1 << " goal " << p->servo_command(s).goal_position_rad << " pos " << p->servo_state(s).position_rad << "\n";
}

TEST(Explore, Stand) {
  auto base = test::scenario_config("stand.yaml");
  base.imu.accel_noise_std_mps2 = 0; base.imu.gyro_noise_std_rad_s = 0;
  auto c = base; run("child it20", c);
  c = base; c.quickstep_iterations = 10; run("child it10", c);
  c = base; c.quickstep_iterations = 15; run("child it15", c);
  c = base; c.servo.armature_mode = ArmatureMode::JointRow; c.quickstep_iterations = 100; run("row it100", c);
}
