#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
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

std::string shipped_urdf() {
  std::ifstream in(test::asset("darwin-op.urdf"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string temp_urdf_path(const std::string& tag) {
  return (std::filesystem::temp_directory_path() / ("darwin-model-" + tag + "-" + std::to_string(::getpid()) + ".urdf")).string();
}

// `text` loaded as the URDF at `path` (written, then removed): "(loaded)" or the loader's one-line error.
std::string load_error(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  std::string err;
  const auto m = load_robot_model(path, test::asset("darwin-op-servos.yaml"), &err);
  std::filesystem::remove(path);
  return m ? std::string("(loaded)") : err;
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
  const std::string urdf = shipped_urdf();
  auto replace_first = [&](const std::string& from, const std::string& to) {
    std::string s = urdf;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? s : s.replace(at, from.size(), to);
  };
  const std::string path = temp_urdf_path("test");
  auto error_of = [&](const std::string& text) { return load_error(path, text); };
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

// TinyXML 2.6.2 (under urdfdom) steps over a multi-byte character by its lead byte's length: a file
// ending in a lead byte (or one before a NUL) made it read past the end of the text (ASan:
// heap-buffer-overflow in TiXmlBase::ReadName, found with fuzz_urdf; its input ends in 0xC7). A file
// that is not UTF-8 text, or holds a NUL, is refused with one line naming the file, line and byte
// before TinyXML sees it; UTF-8 text (the shipped URDF's comments have the section sign, C2 A7) still loads.
TEST(Model, TextThatIsNotUtf8IsRefusedBeforeTheXmlParser) {
  const std::string urdf = shipped_urdf();
  ASSERT_NE(urdf.find("\xc2\xa7"), std::string::npos) << "the shipped URDF has a multi-byte character";
  const std::string path = temp_urdf_path("utf8");
  auto error_of = [&](const std::string& text) { return load_error(path, text); };
  EXPECT_EQ(error_of(urdf), "(loaded)");
  const std::size_t lines = static_cast<std::size_t>(std::count(urdf.begin(), urdf.end(), '\n'));
  const std::string at_end = path + ":" + std::to_string(lines + 1) + ": not UTF-8 text (byte " + std::to_string(urdf.size());
  for (const std::string lead : {"\xc7", "\xe2\x82", "\xf0\x9f\x98"}) {  // a character cut off at the end
    const std::string err = error_of(urdf + lead);
    EXPECT_EQ(err, at_end + " starts a malformed or truncated character)") << err;
  }
  EXPECT_EQ(error_of(urdf + std::string(1, '\0')), at_end + " is NUL)");
  // Malformed in the middle: a lone continuation byte, an overlong form, a surrogate, above U+10FFFF.
  const std::size_t head = urdf.find('\n') + 1;  // the start of line 2
  for (const std::string bad : {"\x80", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xff"}) {
    const std::string err = error_of(urdf.substr(0, head) + bad + urdf.substr(head));
    EXPECT_EQ(err, path + ":2: not UTF-8 text (byte " + std::to_string(head) + " starts a malformed or truncated character)") << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 0);
  }
}

// A link that is the child of two joints (fuzz_urdf: two such joints closed a loop in urdfdom's tree,
// and the loader's walk never ended) is refused in one line naming the link and both joints.
TEST(Model, ALinkWithTwoParentJointsIsRefused) {
  std::string urdf = shipped_urdf();
  // A second joint whose child is the left shoulder, hung from the left upper arm, below it.
  const std::string extra =
      "<joint name=\"loop\" type=\"fixed\"><parent link=\"armUpperL\"/><child link=\"shoulderL\"/></joint>\n";
  ASSERT_NE(urdf.find("<child link=\"shoulderL\""), std::string::npos) << "the shipped URDF's names changed";
  ASSERT_NE(urdf.find("name=\"armUpperL\""), std::string::npos) << "the shipped URDF's names changed";
  urdf.insert(urdf.rfind("</robot>"), extra);
  const std::string err = load_error(temp_urdf_path("loop"), urdf);
  EXPECT_NE(err, "(loaded)");
  EXPECT_NE(err.find("link 'shoulderL' is the child of two joints"), std::string::npos) << err;
  EXPECT_NE(err.find("'loop'"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 0);
}
