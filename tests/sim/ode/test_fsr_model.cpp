// The FSR foot-board model alone (no ODE): bilinear cell weights, CoP, clamping, the loaded flag,
// the sole frame, and the ground-truth sums.
#include <gtest/gtest.h>

#include <cmath>

#include "darwin/sim/ode/fsr_model.hpp"

using namespace darwin::sim::ode;

namespace {

// A 0.10 m x 0.06 m sole: cells at x = +-0.05, y = +-0.03 with no inset.
const Eigen::Vector2d kSole(0.10, 0.06);

FsrModel flat_sole(double inset = 0.0, double threshold = 0.5) {
  FsrModel m(kSole, inset, threshold);
  m.begin_step(Eigen::Isometry3d::Identity());
  return m;
}

double total(const darwin::sim::FootSensors& s) { return s.fsr_newton[0] + s.fsr_newton[1] + s.fsr_newton[2] + s.fsr_newton[3]; }

}  // namespace

TEST(FsrModel, AContactAtACornerLoadsOnlyThatCell) {
  // Cell order [0] front-left, [1] front-right, [2] rear-right, [3] rear-left (x forward, y left).
  const Eigen::Vector3d corners[4] = {{0.05, 0.03, 0}, {0.05, -0.03, 0}, {-0.05, -0.03, 0}, {-0.05, 0.03, 0}};
  for (int k = 0; k < 4; ++k) {
    SCOPED_TRACE("corner " + std::to_string(k));
    FsrModel m = flat_sole();
    m.add_contact(corners[k], Eigen::Vector3d(0, 0, 12.0));
    m.end_step();
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(m.sensors().fsr_newton[c], c == k ? 12.0 : 0.0, 1e-12) << "cell " << c;
    EXPECT_NEAR(m.sensors().cop_x_m, corners[k].x(), 1e-12);
    EXPECT_NEAR(m.sensors().cop_y_m, corners[k].y(), 1e-12);
    EXPECT_TRUE(m.sensors().loaded);
  }
}

TEST(FsrModel, FourEqualCornerForcesPutTheCopAtTheSoleCentre) {
  FsrModel m = flat_sole();
  for (double x : {-0.05, 0.05})
    for (double y : {-0.03, 0.03}) m.add_contact(Eigen::Vector3d(x, y, 0), Eigen::Vector3d(0, 0, 5.0));
  m.end_step();
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(m.sensors().fsr_newton[c], 5.0, 1e-12);
  EXPECT_NEAR(m.sensors().cop_x_m, 0.0, 1e-15);
  EXPECT_NEAR(m.sensors().cop_y_m, 0.0, 1e-15);
}

TEST(FsrModel, CentreContactSplitsEvenly) {
  FsrModel m = flat_sole();
  m.add_contact(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 8.0));
  m.end_step();
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(m.sensors().fsr_newton[c], 2.0, 1e-12);
}

TEST(FsrModel, KeepsTheTotalAndTheCentreOfPressure) {
  FsrModel m = flat_sole();
  const Eigen::Vector3d p[3] = {{0.02, 0.01, 0}, {-0.04, -0.025, 0}, {0.045, -0.005, 0}};
  const double n[3] = {3.0, 7.5, 1.25};
  double fx = 0.0, fy = 0.0;
  for (int i = 0; i < 3; ++i) {
    m.add_contact(p[i], Eigen::Vector3d(0.4, -0.3, n[i]));  // tangential parts do not count
    fx += n[i] * p[i].x();
    fy += n[i] * p[i].y();
  }
  m.end_step();
  EXPECT_NEAR(total(m.sensors()), 11.75, 1e-12);
  EXPECT_NEAR(m.sensors().cop_x_m, fx / 11.75, 1e-12);
  EXPECT_NEAR(m.sensors().cop_y_m, fy / 11.75, 1e-12);
  EXPECT_NEAR(m.sensors().cop_x_m, -0.015638, 1e-6);
}

TEST(FsrModel, ContactsOffTheSoleAreClampedToTheNearestEdge) {
  FsrModel m = flat_sole();
  m.add_contact(Eigen::Vector3d(0.08, -0.05, 0), Eigen::Vector3d(0, 0, 4.0));  // past the front-right corner
  m.end_step();
  EXPECT_NEAR(m.sensors().fsr_newton[1], 4.0, 1e-12);
  EXPECT_NEAR(total(m.sensors()), 4.0, 1e-12);
  EXPECT_NEAR(m.sensors().cop_x_m, 0.05, 1e-12);
  EXPECT_NEAR(m.sensors().cop_y_m, -0.03, 1e-12);

  FsrModel side = flat_sole();
  side.add_contact(Eigen::Vector3d(0.0, 0.10, 0), Eigen::Vector3d(0, 0, 6.0));  // beside the left edge
  side.end_step();
  EXPECT_NEAR(side.sensors().fsr_newton[0], 3.0, 1e-12);
  EXPECT_NEAR(side.sensors().fsr_newton[3], 3.0, 1e-12);
  EXPECT_NEAR(side.sensors().fsr_newton[1] + side.sensors().fsr_newton[2], 0.0, 1e-12);
}

TEST(FsrModel, LoadedAboveTheThreshold) {
  FsrModel light = flat_sole(0.0, 0.5);
  light.add_contact(Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0, 0.4));
  light.end_step();
  EXPECT_FALSE(light.sensors().loaded);
  EXPECT_NEAR(light.sensors().cop_x_m, 0.01, 1e-12);  // the CoP is still there below the threshold

  FsrModel heavy = flat_sole(0.0, 0.5);
  heavy.add_contact(Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0, 0.6));
  heavy.end_step();
  EXPECT_TRUE(heavy.sensors().loaded);
}

TEST(FsrModel, PullingForcesDoNotCount) {
  FsrModel m = flat_sole();
  m.add_contact(Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0, -5.0));
  m.end_step();
  EXPECT_EQ(total(m.sensors()), 0.0);
  EXPECT_FALSE(m.sensors().loaded);
  EXPECT_EQ(m.sensors().cop_x_m, 0.0);
  EXPECT_FALSE(m.ground_truth().valid());
}

TEST(FsrModel, InsetMovesTheCellsIn) {
  FsrModel m = flat_sole(0.01);
  EXPECT_NEAR(m.cell_half_length_m(), 0.04, 1e-15);
  EXPECT_NEAR(m.cell_half_width_m(), 0.02, 1e-15);
  m.add_contact(Eigen::Vector3d(0.04, 0.02, 0), Eigen::Vector3d(0, 0, 2.0));
  m.end_step();
  EXPECT_NEAR(m.sensors().fsr_newton[0], 2.0, 1e-12);
}

TEST(FsrModel, ContactPointsAreTakenInTheSoleFrame) {
  // Sole at (1, 2, 0) turned +90 deg: its forward (x) is world +y, its left (y) world -x.
  FsrModel m(kSole, 0.0, 0.5);
  Eigen::Isometry3d sole = Eigen::Isometry3d::Identity();
  sole.translate(Eigen::Vector3d(1, 2, 0));
  sole.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  m.begin_step(sole);
  m.add_contact(Eigen::Vector3d(1.0 - 0.03, 2.05, 0), Eigen::Vector3d(0, 0, 9.0));  // front-left in the sole
  m.end_step();
  EXPECT_NEAR(m.sensors().fsr_newton[0], 9.0, 1e-9);
  EXPECT_NEAR(m.sensors().cop_x_m, 0.05, 1e-9);
  EXPECT_NEAR(m.sensors().cop_y_m, 0.03, 1e-9);
  // Ground truth in the world frame.
  ASSERT_TRUE(m.ground_truth().valid());
  EXPECT_NEAR(m.ground_truth().xy().x(), 0.97, 1e-12);
  EXPECT_NEAR(m.ground_truth().xy().y(), 2.05, 1e-12);
}

TEST(FsrModel, CellsMeasureAlongTheSoleGroundTruthAlongTheGround) {
  // A sole tipped 0.2 rad about y on flat ground, a vertical 10 N force: the cells see 10 cos 0.2,
  // the ground truth 10.
  FsrModel m(kSole, 0.0, 0.5, Eigen::Vector3d::UnitZ());
  Eigen::Isometry3d sole = Eigen::Isometry3d::Identity();
  sole.rotate(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  m.begin_step(sole);
  m.add_contact(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 10.0));
  m.end_step();
  EXPECT_NEAR(total(m.sensors()), 10.0 * std::cos(0.2), 1e-12);
  EXPECT_NEAR(m.ground_truth().force_n(), 10.0, 1e-12);
}

TEST(FsrModel, BeginStepClearsTheSums) {
  FsrModel m = flat_sole();
  m.add_contact(Eigen::Vector3d(0.05, 0.03, 0), Eigen::Vector3d(0, 0, 10.0));
  m.end_step();
  m.begin_step(Eigen::Isometry3d::Identity());
  m.end_step();
  EXPECT_EQ(total(m.sensors()), 0.0);
  EXPECT_FALSE(m.sensors().loaded);
  EXPECT_EQ(m.ground_truth().force_n(), 0.0);
}

TEST(PressureCentre, ForceWeightedMeanOfThePoints) {
  PressureCentre c;
  EXPECT_FALSE(c.valid());
  c.add(1.0, Eigen::Vector3d(0, 0, 0));
  c.add(3.0, Eigen::Vector3d(0.4, -0.8, 0.1));
  ASSERT_TRUE(c.valid());
  EXPECT_DOUBLE_EQ(c.force_n(), 4.0);
  EXPECT_NEAR(c.xy().x(), 0.3, 1e-15);
  EXPECT_NEAR(c.xy().y(), -0.6, 1e-15);
  c.clear();
  EXPECT_FALSE(c.valid());
}
