// The link-by-link mass model (core/body_mass.hpp) against the numbers darwin-op-model.md states for it,
// and the direction its joints move the links.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "darwin/controller/body_mass.hpp"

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

}  // namespace
