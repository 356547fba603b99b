// Scenario files: the shipped ones load, and bad ones fail with a message naming line and key.
#include <gtest/gtest.h>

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
