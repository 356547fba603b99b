// The bytes carry the physics: the paper's sideways push, applied to the standing ODE robot, shows in
// the CM730 accelerometer counts that a host reads over the bus with the hil BusMaster.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <vector>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "sim_process.hpp"

#ifdef DARWIN_SIM_TEST_HAVE_ODE

using namespace darwin;
namespace p = darwin::protocols;

namespace {

// ACCEL_X (lateral) and ACCEL_Y (fore-aft) counts, one per 10 ms lockstep period, for `seconds`.
struct Trace {
  std::vector<int> accel_x, accel_y, accel_z;
};

Trace read_accelerometer(const std::string& scenario, double seconds) {
  sim::apptest::SimProcess sim({"--plant", "ode", "--clock", "lockstep", "--scenario", scenario}, false);
  auto opened = hil::SerialLink::open(sim.link());
  EXPECT_TRUE(opened.link) << opened.status.message;
  Trace t;
  if (!opened.link) return t;
  // Lockstep: waiting longer changes nothing in the simulation, so the deadline is generous for
  // loaded CI machines.
  hil::BusMasterConfig config;
  config.timing.margin = std::chrono::milliseconds(500);
  hil::BusMaster bus(*opened.link, config);
  const std::vector<p::BulkReadEntry> entries{{p::cm730::kId, p::cm730::kAccelX, 6}};
  hil::BulkRead plan(entries);
  for (int k = 0; k < static_cast<int>(seconds / 0.01); ++k) {
    const auto r = bus.bulk_read(plan);
    EXPECT_TRUE(r.ok()) << r.message();
    std::uint16_t x = 0, y = 0, z = 0;
    plan.word(p::cm730::kId, p::cm730::kAccelX, x);
    plan.word(p::cm730::kId, p::cm730::kAccelY, y);
    plan.word(p::cm730::kId, p::cm730::kAccelZ, z);
    t.accel_x.push_back(x), t.accel_y.push_back(y), t.accel_z.push_back(z);
  }
  return t;
}

int max_deviation(const std::vector<int>& v, std::size_t from, std::size_t to, double centre) {
  int worst = 0;
  for (std::size_t i = from; i < to && i < v.size(); ++i) worst = std::max(worst, static_cast<int>(std::lround(std::abs(v[i] - centre))));
  return worst;
}

double mean(const std::vector<int>& v, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t i = from; i < to; ++i) s += v[i];
  return s / static_cast<double>(to - from);
}

}  // namespace

TEST(PhysicsOverTheBus, SidewaysPushShowsInTheAccelerometerCounts) {
  const Trace t = read_accelerometer(std::string(DARWIN_ASSETS_DIR) + "/scenarios/push-sideways.yaml", 2.5);
  ASSERT_EQ(t.accel_x.size(), 250u);
  // Standing before the push (t = 0.5 .. 1.45 s): upright, quiet.
  const double rest_x = mean(t.accel_x, 50, 145), rest_z = mean(t.accel_z, 50, 145);
  EXPECT_NEAR(rest_z, 640, 12) << "upright ACCEL_Z reads about +1 g";
  const int quiet = max_deviation(t.accel_x, 50, 145, rest_x);
  EXPECT_LE(quiet, 10) << "standing still, the lateral accelerometer stays within contact chatter";
  // The push at t = 1.5 s for 0.1 s towards the robot's left: ACCEL_X is positive to the right, so the
  // counts drop, well outside the standing noise.
  const int pushed = max_deviation(t.accel_x, 150, 200, rest_x);
  std::printf("ACCEL_X at rest %.1f counts (quiet band +-%d), during the push up to %d counts away\n", rest_x, quiet, pushed);
  EXPECT_GE(pushed, 3 * std::max(quiet, 5)) << "the push must be visible in the counts read over the bus";
  const auto lowest = *std::min_element(t.accel_x.begin() + 150, t.accel_x.begin() + 200);
  EXPECT_LT(lowest, rest_x - 15) << "a push to the left reads as a drop of ACCEL_X";
}

TEST(PhysicsOverTheBus, StandingWithoutAPushStaysQuiet) {
  const Trace t = read_accelerometer(std::string(DARWIN_ASSETS_DIR) + "/scenarios/stand.yaml", 2.5);
  ASSERT_EQ(t.accel_x.size(), 250u);
  const double rest_x = mean(t.accel_x, 50, 145);
  EXPECT_LE(max_deviation(t.accel_x, 150, 200, rest_x), 10) << "the response above comes from the push";
}

#endif
