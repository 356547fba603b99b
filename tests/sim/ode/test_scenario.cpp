// Scenario files: the shipped ones load, and bad ones fail with a message naming line and key.
#include <gtest/gtest.h>

#include <fstream>

#include "darwin/sim/ode/scenario.hpp"
#include "test_util.hpp"

using namespace darwin::sim::ode;

namespace {
std::string error_of(const std::string& text) {
  std::string err;
  auto s = parse_scenario(text, "bad.yaml", &err);
  EXPECT_FALSE(s) << "accepted:\n" << text;
  return err;
}
}  // namespace

TEST(Scenario, ShippedStandLoads) {
  std::string err;
  auto s = load_scenario(test::asset("scenarios/stand.yaml"), &err);
  ASSERT_TRUE(s) << err;
  EXPECT_EQ(s->name, "stand");
  EXPECT_DOUBLE_EQ(s->end_time_s, 10.0);
  EXPECT_EQ(s->start_counts[0], 1498);   // walkready, dynamixel-cm730-mx28.md §5.3
  EXPECT_EQ(s->start_counts[12], 2653);
  EXPECT_EQ(s->start_counts[19], 2161);
  EXPECT_TRUE(s->pushes.empty());
}

TEST(Scenario, ShippedPushSidewaysLoads) {
  std::string err;
  auto s = load_scenario(test::asset("scenarios/push-sideways.yaml"), &err);
  ASSERT_TRUE(s) << err;
  ASSERT_EQ(s->pushes.size(), 1u);
  EXPECT_DOUBLE_EQ(s->pushes[0].start_s, 1.5);
  EXPECT_GT(std::abs(s->pushes[0].force_world_n.y()), 0.0);  // sideways
  EXPECT_DOUBLE_EQ(s->pushes[0].force_world_n.x(), 0.0);
}

TEST(Scenario, EmptyIsTheDefault) {
  std::string err;
  auto s = parse_scenario("", "empty.yaml", &err);
  ASSERT_TRUE(s) << err;
  EXPECT_EQ(s->start_counts[5], 2048);
  EXPECT_TRUE(s->torque_on);
}

TEST(Scenario, UnknownKeyNamesKeyAndLine) {
  const std::string err = error_of("name: x\nend_time: 2\npushs: []\n");
  EXPECT_NE(err.find("bad.yaml:3"), std::string::npos) << err;
  EXPECT_NE(err.find("pushs"), std::string::npos) << err;
}

TEST(Scenario, WrongTypeNamesKeyAndLine) {
  const std::string err = error_of("pushes:\n  - {time: soon, duration: 0.1, force: [0, 1, 0]}\n");
  EXPECT_NE(err.find("bad.yaml:2"), std::string::npos) << err;
  EXPECT_NE(err.find("pushes[0].time"), std::string::npos) << err;
}

TEST(Scenario, MissingRequiredKey) {
  const std::string err = error_of("pushes:\n  - {time: 1.0, force: [0, 1, 0]}\n");
  EXPECT_NE(err.find("duration"), std::string::npos) << err;
}

TEST(Scenario, BadVectorAndRanges) {
  EXPECT_NE(error_of("pushes: [{time: 1, duration: 0.1, force: [0, 1]}]").find("force"), std::string::npos);
  EXPECT_NE(error_of("start_pose: {counts: [1, 2, 3]}").find("start_pose.counts"), std::string::npos);
  EXPECT_NE(error_of("ground: {slope_deg: 60}").find("ground.slope_deg"), std::string::npos);
  EXPECT_NE(error_of("end_time: -1").find("end_time"), std::string::npos);
  EXPECT_NE(error_of("buttons: [{time: 1, button: reset}]").find("buttons[0].button"), std::string::npos);
  EXPECT_NE(error_of("extra_trunk_mass: {mass: -1}").find("extra_trunk_mass.mass"), std::string::npos);
}

TEST(Scenario, SyntaxErrorHasLine) {
  const std::string err = error_of("name: x\npushes: [ {time: 1\n");
  EXPECT_NE(err.find("bad.yaml:"), std::string::npos) << err;
  EXPECT_NE(err.find("syntax"), std::string::npos) << err;
}

TEST(Scenario, MissingFile) {
  std::string err;
  EXPECT_FALSE(load_scenario("/nonexistent/scenario.yaml", &err));
  EXPECT_NE(err.find("/nonexistent/scenario.yaml"), std::string::npos) << err;
}

// The one format of every YAML file of the project (hil/yaml_config.hpp), the same as darwin-walk's
// configuration and darwin-sim's faults file.
TEST(Scenario, ErrorsAreFileLineColumnKeyWhat) {
  EXPECT_EQ(error_of("name: x\nend_time: 2\npushs: []\n").rfind("bad.yaml:3:1: 'pushs': unknown key (allowed: name, end_time, ", 0), 0u);
  EXPECT_EQ(error_of("pushes:\n  - {time: soon, duration: 0.1, force: [0, 1, 0]}\n"),
            "bad.yaml:2:12: 'pushes[0].time': expected a number, got 'soon'");
  EXPECT_EQ(error_of("pushes:\n  - {time: -1, duration: 0.1, force: [0, 1, 0]}\n"), "bad.yaml:2:12: 'pushes[0].time': must be >= 0, got -1");
  EXPECT_EQ(error_of("end_time: -1\n"), "bad.yaml:1:11: 'end_time': must be > 0, got -1");
  EXPECT_EQ(error_of("ground: {slope_deg: 60}\n"), "bad.yaml:1:21: 'ground.slope_deg': must be in (-45, 45), got 60");
  EXPECT_EQ(error_of("start_pose: {counts: [1, 2, 3]}\n"),
            "bad.yaml:1:22: 'start_pose.counts': expected a list of 20 servo values (IDs 1..20)");
  EXPECT_EQ(error_of("buttons: [{time: 1, button: reset}]\n"),
            "bad.yaml:1:29: 'buttons[0].button': expected one of mode, start, got 'reset'");
  EXPECT_EQ(error_of("held:\n  - {time: 0, duration: 1, turn: {axis: w, angle_deg: 90}}\n"),
            "bad.yaml:2:41: 'held[0].turn.axis': expected one of x, y, z, got 'w'");
  EXPECT_EQ(error_of("name: a\nname: b\n"), "bad.yaml:2:1: 'name': duplicate key");
  EXPECT_EQ(error_of("[1, 2]\n"), "bad.yaml:1:1: expected a mapping (key: value)");
}

TEST(Scenario, FileAndTextEntryPointsAgree) {
  const std::string path = ::testing::TempDir() + "scenario_entry_points.yaml";
  std::ofstream(path) << "end_time: 2\nbogus: 1\n";
  std::string err;
  EXPECT_FALSE(load_scenario(path, &err));
  EXPECT_EQ(err.rfind(path + ":2:1: 'bogus': unknown key", 0), 0u) << err;
  EXPECT_FALSE(load_scenario("/nonexistent/scenario.yaml", &err));
  EXPECT_EQ(err, "/nonexistent/scenario.yaml: cannot open file (No such file or directory)");
  std::ofstream(path) << "end_time: 2.5\npushes: [{time: 1, duration: 0.1, force: [0, 5, 0]}]\n";
  auto a = load_scenario(path, &err);
  ASSERT_TRUE(a) << err;
  auto b = parse_scenario("end_time: 2.5\npushes: [{time: 1, duration: 0.1, force: [0, 5, 0]}]\n", "x.yaml", &err);
  ASSERT_TRUE(b) << err;
  EXPECT_EQ(a->end_time_s, b->end_time_s);
  ASSERT_EQ(a->pushes.size(), 1u);
  EXPECT_EQ(a->pushes[0].force_world_n, b->pushes[0].force_world_n);
  EXPECT_EQ(a->source, path);
  EXPECT_EQ(b->source, "x.yaml");
}

TEST(Scenario, ShippedImuCalibrationLoads) {
  std::string err;
  auto s = load_scenario(test::asset("scenarios/imu-calibration.yaml"), &err);
  ASSERT_TRUE(s) << err;
  ASSERT_EQ(s->held.size(), 9u);
  const auto& up = s->held[0];
  EXPECT_EQ(up.motion, HoldSegment::Motion::Pose);
  EXPECT_EQ(up.pose_name, "upright");
  ASSERT_TRUE(up.height_m);
  EXPECT_DOUBLE_EQ(*up.height_m, 0.55);
  EXPECT_DOUBLE_EQ(up.move_s, 1.5);
  EXPECT_DOUBLE_EQ(up.ramp_s, 0.375);  // default: a quarter of a short move
  const auto& ccw = s->held[1];
  EXPECT_EQ(ccw.motion, HoldSegment::Motion::Turn);
  EXPECT_EQ(ccw.turn_axis, 2);
  EXPECT_NEAR(ccw.turn_rad, 2 * M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(ccw.ramp_s, 2.5);
  EXPECT_NEAR(s->held[2].turn_rad, -2 * M_PI, 1e-12);
  EXPECT_EQ(s->held[5].pose_name, "on_front");
  // Each segment starts where the previous one ends: the robot is never let go before the end.
  for (size_t i = 1; i < s->held.size(); ++i)
    EXPECT_DOUBLE_EQ(s->held[i].start_s, s->held[i - 1].start_s + s->held[i - 1].duration_s) << i;
}

TEST(Scenario, HeldPosesAreTheNamedOrientations) {
  // Gravity's direction seen in the trunk frame for each named pose.
  auto up_in_trunk = [](const char* name) { return Eigen::Vector3d(named_hold_pose(name)->conjugate() * Eigen::Vector3d::UnitZ()); };
  EXPECT_TRUE(up_in_trunk("upright").isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(up_in_trunk("upside_down").isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  EXPECT_TRUE(up_in_trunk("on_back").isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));        // front up
  EXPECT_TRUE(up_in_trunk("on_front").isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
  EXPECT_TRUE(up_in_trunk("on_left_side").isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));  // left side down
  EXPECT_TRUE(up_in_trunk("on_right_side").isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_FALSE(named_hold_pose("sideways"));
}

TEST(Scenario, HeldErrorsNameTheKey) {
  auto err = [](const std::string& held) { return error_of("held:\n" + held); };
  EXPECT_NE(err("  - {time: 0, duration: 1, pose: sideways}\n").find("bad.yaml:2"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, pose: sideways}\n").find("'held[0].pose': expected one of upright"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, turn: {axis: w, angle_deg: 90}}\n").find("'held[0].turn.axis'"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, turn: {axis: z}}\n").find("angle_deg"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, turn: {axis: z, angle_deg: 0}}\n").find("'held[0].turn.angle_deg'"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, move: 2}\n").find("'held[0].move': must be > 0 and at most the duration"),
            std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 2, ramp: 1.5}\n").find("'held[0].ramp'"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, height: -1}\n").find("'held[0].height'"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, pose: upright, turn: {axis: z, angle_deg: 90}}\n").find("exclude each other"),
            std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, rpy_deg: [0, 90]}\n").find("'held[0].rpy_deg'"), std::string::npos);
  EXPECT_NE(err("  - {time: 0, duration: 1, spin: 3}\n").find("'held[0].spin': unknown key"), std::string::npos);
  EXPECT_NE(err("  - {duration: 1}\n").find("missing required key 'time'"), std::string::npos);
  const std::string overlap = err("  - {time: 0, duration: 2}\n  - {time: 1.5, duration: 1}\n");
  EXPECT_NE(overlap.find("bad.yaml:3"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("'held[1].time': starts at 1.5 s, before held[0] ends (2 s)"), std::string::npos) << overlap;
  EXPECT_NE(error_of("held: {time: 0}\n").find("'held': expected a list"), std::string::npos);
}
