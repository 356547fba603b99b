// The per-tick path does not allocate: counts global operator new around a walk whose command
// changes every tick (so the planner replans every tick). Dynamic-size Eigen objects would use
// malloc directly and escape this counter; the tick path uses fixed-size Eigen types only.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "darwin/controller/state_estimator.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace darwin::controller;

// Each ZMP correction (none; Kajita's second stage, which rolls the plan ahead every tick).
class TickAllocation : public ::testing::TestWithParam<PatternGeneratorParams::ZmpCorrection> {};

TEST_P(TickAllocation, TickDoesNotAllocate) {
  PatternGeneratorParams p;
  p.zmp_correction = GetParam();
  auto created = WalkingPatternGenerator::create(p);
  ASSERT_TRUE(created) << created.error();
  auto g = std::move(*created);
  for (int k = 0; k < 100; ++k) g.tick({{0.1, 0, 0, true}, {}});
  long worst = 0;
  int failures = 0;
  for (int k = 0; k < 2000; ++k) {
    TickInput in;
    in.command = {0.1 + 0.05 * std::sin(k * 0.01), 0.02 * std::cos(k * 0.013), 0.3 * std::sin(k * 0.007),
                  k < 1500};
    in.u_s = Eigen::Vector2d(0.1, -0.1);
    const long before = g_allocations.load();
    const TickOutput o = g.tick(in);
    worst = std::max(worst, g_allocations.load() - before);
    failures += o.status != TickStatus::Ok;
  }
  EXPECT_EQ(worst, 0);
  EXPECT_EQ(failures, 0);
  const long before = g_allocations.load();
  { std::vector<int> v(10); }
  EXPECT_GT(g_allocations.load(), before);  // the counter does count
}

INSTANTIATE_TEST_SUITE_P(PatternGenerator, TickAllocation,
                         ::testing::Values(PatternGeneratorParams::ZmpCorrection::None,
                                           PatternGeneratorParams::ZmpCorrection::Multibody));

TEST(StateEstimator, UpdateDoesNotAllocate) {
  auto g = std::move(*WalkingPatternGenerator::create({}));
  auto est = std::move(*StateEstimator::create({}));
  EstimatorSensors s;
  s.left = {true, {0.01, 0.0}, 10.0};
  s.right = {true, {0.0, 0.0}, 10.0};
  long worst = 0;
  int failures = 0;
  for (int k = 0; k < 500; ++k) {
    const TickOutput o = g.tick({{0.1, 0.0, 0.1, true}, {}});
    s.servo_angles = o.servo_angles;
    s.specific_force = Eigen::Vector3d(0.3 * std::sin(k * 0.1), 0.2, 9.81);
    s.angular_rate = Eigen::Vector3d(0.01, -0.02, 0.0);
    s.left.force = 10.0 + 10.0 * std::sin(k * 0.05);  // FSR support switching on and off
    const EstimatorPlan plan = plan_of(o);
    const long before = g_allocations.load();
    failures += est.update(s, plan) != EstimatorStatus::Ok;
    worst = std::max(worst, g_allocations.load() - before);
  }
  EXPECT_EQ(worst, 0);
  EXPECT_EQ(failures, 0);
}
