#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "darwin/sim/ode/model.hpp"
#include "test_util.hpp"

using namespace darwin::sim::ode;
using darwin::sim::kServoCount;

namespace {

RobotModel load() {
  std::string err;
  auto m = load_robot_model(test::asset("darwin-op.urdf"), test::asset("darwin-op-servos.yaml"), &err);
  EXPECT_TRUE(m.has_value()) << err;
  return m ? *m : RobotModel{};
}

}  // namespace

TEST(Model, TotalMassIsWebotsModel) {
  const RobotModel m = load();
  EXPECT_EQ(m.links.size(), 21u);
  EXPECT_EQ(m.joints.size(), 20u);
  EXPECT_NEAR(m.total_mass(), 2.925, 0.01 * 2.925);
}

TEST(Model, ZeroPoseCenterOfMass) {
  const RobotModel m = load();
  // Torso origin 0.3417 m above the soles at the zero pose (darwin-op-model.md §5).
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  root.translation() = Eigen::Vector3d(0, 0, 0.3417);
  const Eigen::Vector3d com = m.center_of_mass(m.forward_kinematics(root, {}));
  EXPECT_NEAR(com.x(), -0.0191, 0.003);
  EXPECT_NEAR(com.y(), 0.0, 0.003);
  EXPECT_NEAR(com.z(), 0.2141, 0.003);
}

TEST(Model, CadTorsoVariantMovesTheCom) {
  RobotModel m = load();
  std::string err;
  ASSERT_TRUE(apply_torso_com_variant(m, test::asset("darwin-op-variants.yaml"), "cad", &err)) << err;
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  root.translation() = Eigen::Vector3d(0, 0, 0.3417);
  const Eigen::Vector3d com = m.center_of_mass(m.forward_kinematics(root, {}));
  // darwin-op-model.md §5.3: about x = -0.009, z = 0.228.
  EXPECT_NEAR(com.x(), -0.009, 0.003);
  EXPECT_NEAR(com.z(), 0.228, 0.003);
  EXPECT_FALSE(apply_torso_com_variant(m, test::asset("darwin-op-variants.yaml"), "nonsense", &err));
  EXPECT_NE(err.find("nonsense"), std::string::npos) << err;
}

TEST(Model, ServoMapCoversAllTwentyIds) {
  const RobotModel m = load();
  for (int s = 0; s < kServoCount; ++s) {
    EXPECT_EQ(m.servos[s].id, s + 1);
    EXPECT_GE(m.servos[s].joint_index, 0);
  }
  EXPECT_EQ(m.servos[0].joint, "ShoulderR");
  EXPECT_EQ(m.servos[12].name, "R_KNEE");
  EXPECT_EQ(m.servos[19].joint, "Head");
}

TEST(Model, SoleAndImuFrames) {
  const RobotModel m = load();
  for (int f = 0; f < 2; ++f) {
    ASSERT_GE(m.foot_link[f], 0);
    const auto& sole = m.links[m.foot_link[f]].shapes[m.sole_shape[f]];
    EXPECT_NEAR(sole.box_size.x(), 0.105, 1e-9);
    EXPECT_NEAR(sole.box_size.y(), 0.066, 1e-9);
    EXPECT_NEAR(sole.box_size.z(), 0.013, 1e-9);
    // sole plane 0.0335 m below the ankle axis (RF ANKLE_LENGTH)
    EXPECT_NEAR(sole.pose.translation().z() - 0.0065, -0.0335, 1e-6);
  }
  const auto& acc = m.frames[m.accelerometer_frame];
  EXPECT_EQ(acc.link, m.trunk_link);
  EXPECT_NEAR(acc.pose.translation().x(), -0.010, 1e-9);
  EXPECT_NEAR(acc.pose.translation().z(), -0.0684, 1e-9);
}

TEST(Model, MissingFileIsAClearError) {
  std::string err;
  auto m = load_robot_model("/nonexistent/robot.urdf", test::asset("darwin-op-servos.yaml"), &err);
  EXPECT_FALSE(m);
  EXPECT_NE(err.find("/nonexistent/robot.urdf"), std::string::npos) << err;
}

// A collision of negative size made ODE abort (dCreateBox: "Bad argument(s) in dxBox()") in darwin-sim
// after the model had loaded, and a collision with a number urdfdom could not read was left out with
// only a console message. Found with tests/sim/fuzz (fuzz_urdf). Each is now an error at load.
TEST(Model, CollisionsOfNoSizeAndNonFiniteValuesAreRefused) {
  std::ifstream in(test::asset("darwin-op.urdf"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string urdf = ss.str();
  auto replace_first = [&](const std::string& from, const std::string& to) {
    std::string s = urdf;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? s : s.replace(at, from.size(), to);
  };
  const std::string path = (std::filesystem::temp_directory_path() / ("darwin-model-test-" + std::to_string(::getpid()) + ".urdf")).string();
  auto error_of = [&](const std::string& text) {
    std::ofstream(path) << text;
    std::string err;
    const auto m = load_robot_model(path, test::asset("darwin-op-servos.yaml"), &err);
    std::filesystem::remove(path);
    return m ? std::string("(loaded)") : err;
  };
  EXPECT_EQ(error_of(urdf), "(loaded)");
  const auto box = urdf.substr(urdf.find("<box size=\""), urdf.find("/>", urdf.find("<box size=\"")) - urdf.find("<box size=\""));
  for (const std::string size : {"0.1 -1 0.05", "0.1 0 0.05"}) {
    const std::string err = error_of(replace_first(box, "<box size=\"" + size + "\""));
    EXPECT_NE(err.find(": link 'body': collision 'torso_low' needs finite, positive sizes and a finite origin"), std::string::npos)
        << size << ": " << err;
  }
  EXPECT_NE(error_of(replace_first("<sphere radius=\"", "<sphere radius=\"-")).find("needs finite, positive sizes"), std::string::npos);
  // Numbers urdfdom cannot read: it said so and went on without the collision; now that is an error.
  for (const std::string size : {"nan 0.1 0.1", "inf 0.1 0.1"}) {
    const std::string err = error_of(replace_first(box, "<box size=\"" + size + "\""));
    EXPECT_NE(err.find(": urdfdom could not read all of the file: "), std::string::npos) << size << ": " << err;
    EXPECT_NE(err.find("Could not parse collision element for Link [body]"), std::string::npos) << size << ": " << err;
  }
  EXPECT_NE(error_of(replace_first("<origin xyz=\"0.028", "<origin xyz=\"nan")), "(loaded)");
  EXPECT_NE(error_of(replace_first("<mass value=\"0.975599\"", "<mass value=\"inf\"")), "(loaded)");
}
