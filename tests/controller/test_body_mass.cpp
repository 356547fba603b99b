// The link-by-link mass model (core/body_mass.hpp) against the numbers darwin-op-model.md states for it,
// and the direction its joints move the links.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "darwin/controller/body_mass.hpp"
#include "darwin/controller/cart_table.hpp"

namespace {

using namespace darwin::controller;

TEST(BodyMass, ZeroPoseIsTheDocumentedWholeBodyCom) {
  const BodyMassModel m;
  EXPECT_NEAR(m.total_mass(), 2.92532, 1e-5);  // §4
  // §5.1: whole-body COM at the zero pose x = -0.0191, y = 0, z = 0.2141 m above the soles; the torso
  // origin is 0.3417 m up.
  const Eigen::Vector3d c = body_com(m, ServoAngles{});
  EXPECT_NEAR(c.x(), -0.0191, 1e-4);
  EXPECT_NEAR(c.y(), 0.0, 1e-4);  // the neck and head are 1 mm off the midline
  EXPECT_NEAR(c.z(), 0.2141 - 0.3417, 1e-4);
}

TEST(BodyMass, JointsMoveTheirLinksAndEverythingBelow) {
  const BodyMassModel m;
  const Eigen::Vector3d zero = body_com(m, ServoAngles{});
  // Both arms swung from hanging down to pointing back (servo convention, +rotation about the §5.2
  // axis: the right shoulder's axis is -y, the left's +y, so back is -90 deg right and +90 deg left):
  // the COM moves back and up.
  ServoAngles q{};
  q[0] = -std::numbers::pi / 2, q[1] = std::numbers::pi / 2;  // IDs 1, 2
  const Eigen::Vector3d back = body_com(m, q);
  EXPECT_LT(back.x(), zero.x() - 0.005);
  EXPECT_GT(back.z(), zero.z() + 0.002);
  EXPECT_NEAR(back.y(), zero.y(), 1e-9);  // mirror images
  // One arm moves it half as far, and not sideways: the arm swings in its own sagittal plane.
  ServoAngles r{};
  r[0] = -std::numbers::pi / 2;
  const Eigen::Vector3d one = body_com(m, r);
  EXPECT_NEAR(one.x() - zero.x(), (back.x() - zero.x()) / 2, 1e-9);
  EXPECT_NEAR(one.y(), zero.y(), 1e-9);
  // A left knee flexion (ID 14; flexion is a negative servo angle on the left) swings the left shank and
  // foot back and up.
  ServoAngles k{};
  k[13] = -1.0;
  EXPECT_LT(body_com(m, k).x(), zero.x() - 0.005);
  EXPECT_GT(body_com(m, k).z(), zero.z() + 0.002);
  // Head pan about z leaves the COM height alone.
  ServoAngles h{};
  h[18] = 1.0;
  EXPECT_NEAR(body_com(m, h).z(), zero.z(), 1e-12);
}

// A crouched pose with the arms back and one leg lifted, and a torso placement in the world.
ServoAngles some_pose() {
  ServoAngles q{};
  q[0] = -0.8, q[1] = 0.8, q[4] = -0.5, q[5] = 0.5;            // arms back, elbows bent
  q[10] = -0.6, q[11] = 0.9, q[12] = 1.1, q[13] = -1.1;  // hips and knees bent, the left hip further
  q[14] = 0.5, q[15] = -0.5, q[9] = 0.05;                  // ankles, a little left hip roll
  return q;
}

TEST(BodyMass, MassPointsWeighToTheWholeBodyCom) {
  const BodyMassModel m;
  const BodyMassPoints p = body_mass_points(m, some_pose());
  // Summed here with the masses as the model states them, not through body_point_mass.
  Eigen::Vector3d moment = m.torso_mass * p[0];
  for (int i = 0; i < kBodyServos; ++i) moment += m.links[static_cast<std::size_t>(i)].mass * p[static_cast<std::size_t>(i) + 1];
  EXPECT_LT((moment / m.total_mass() - body_com(m, some_pose())).norm(), 1e-15);
  EXPECT_EQ(p[0], m.torso_com);  // the torso does not move in its own frame
  // In the world, every point moves with the torso.
  const Eigen::Isometry3d torso = Eigen::Translation3d(0.1, 0.2, 0.3) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  const BodyMassPoints w = body_mass_points(m, some_pose(), torso);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_LT((w[i] - torso * p[i]).norm(), 1e-15) << i;
  // with_legs: the arms and head from one pose, the legs from another.
  std::array<double, 12> legs{};
  for (std::size_t k = 0; k < legs.size(); ++k) legs[k] = 0.01 * static_cast<double>(k + 1);
  const ServoAngles q = with_legs(some_pose(), legs);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(q[i], i >= 6 && i < 18 ? legs[i - 6] : some_pose()[i]) << i;
}

// Cross-checks of the multibody ZMP against the two cases with a known answer.
TEST(BodyMass, MultibodyZmpAtRestIsTheComsGroundProjection) {
  const BodyMassModel m;
  const Eigen::Isometry3d torso = Eigen::Translation3d(0.3, -0.2, 0.32) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
  const BodyMassPoints p = body_mass_points(m, some_pose(), torso);
  const Eigen::Vector3d com = torso * body_com(m, some_pose());
  const Eigen::Vector2d zmp = multibody_zmp(m, p, p, p, 0.01);
  EXPECT_LT((zmp - com.head<2>()).norm(), 1e-12);
  // The ground plane does not matter at rest.
  EXPECT_LT((multibody_zmp(m, p, p, p, 0.01, 9.81, -0.05) - com.head<2>()).norm(), 1e-12);
}

TEST(BodyMass, MultibodyZmpOfABodyAcceleratingAsOneIsTheCartTableZmp) {
  const BodyMassModel m;
  const double T = 0.01;
  const Eigen::Vector3d v(0.12, -0.05, 0), a(1.3, -0.9, 0);  // horizontal: the cart-table's case
  const Eigen::Isometry3d torso(Eigen::Translation3d(0.0, 0.0, 0.323));
  const BodyMassPoints rest = body_mass_points(m, some_pose(), torso);
  auto at = [&](double t) {
    BodyMassPoints p = rest;
    for (auto& x : p) x += v * t + 0.5 * a * t * t;
    return p;
  };
  const Eigen::Vector2d zmp = multibody_zmp(m, at(-T), at(0), at(T), T);
  const Eigen::Vector3d com = torso * body_com(m, some_pose());
  auto cart = CartTableModel::create({com.z(), T, 9.81});
  ASSERT_TRUE(cart);
  EXPECT_NEAR(zmp.x(), cart->zmp({com.x(), v.x(), a.x()}), 1e-9);
  EXPECT_NEAR(zmp.y(), cart->zmp({com.y(), v.y(), a.y()}), 1e-9);
  // A vertical acceleration scales the horizontal one's effect by g / (g + zdd).
  const Eigen::Vector3d up(0, 0, 2.0);
  auto lifted = [&](double t) {
    BodyMassPoints p = at(t);
    for (auto& x : p) x += 0.5 * up * t * t;
    return p;
  };
  const Eigen::Vector2d zmp_up = multibody_zmp(m, lifted(-T), lifted(0), lifted(T), T);
  EXPECT_NEAR(zmp_up.x(), com.x() - com.z() * a.x() / (9.81 + up.z()), 1e-9);
  EXPECT_NEAR(zmp_up.y(), com.y() - com.z() * a.y() / (9.81 + up.z()), 1e-9);
}

TEST(BodyMass, AFallingBodyHasNoZmp) {
  const BodyMassModel m;
  const BodyMassPoints rest = body_mass_points(m, ServoAngles{});
  auto at = [&](double t) {
    BodyMassPoints p = rest;
    for (auto& x : p) x.z() -= 0.5 * 9.81 * t * t;
    return p;
  };
  EXPECT_TRUE(std::isnan(multibody_zmp(m, at(-0.01), at(0), at(0.01), 0.01).x()));
}

}  // namespace
