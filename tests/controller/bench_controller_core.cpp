// One pattern-generator tick (planner update, ZMP preview window, preview control on x and y,
// swing foot, IK of both legs) while walking, and its parts.
#include <benchmark/benchmark.h>

#include "darwin/controller/walking_pattern_generator.hpp"

using namespace darwin::controller;

// Argument: 0 = the cart-table plan alone, 1 = with Kajita's second stage (zmp_correction multibody,
// which rolls the plan 0.8 s ahead every tick); compare the two in one run.
static void BM_PatternGeneratorTick(benchmark::State& state) {
  PatternGeneratorParams p;
  if (state.range(0) == 1) p.zmp_correction = PatternGeneratorParams::ZmpCorrection::Multibody;
  auto g = std::move(*WalkingPatternGenerator::create(p));
  const TickInput in{{0.15, 0.02, 0.2, true}, {}};
  for (int k = 0; k < 200; ++k) g.tick(in);  // into steady walking
  for (auto _ : state) {
    auto o = g.tick(in);
    benchmark::DoNotOptimize(o);
    if (g.next_tick() > 100000) g.reset();  // keep the walk bounded
  }
}
BENCHMARK(BM_PatternGeneratorTick)->Arg(0)->Arg(1);

static void BM_PreviewStepOneAxis(benchmark::State& state) {
  auto pc = std::move(*PreviewController::create({}));
  std::vector<double> ref(pc.horizon_steps() + 1, 0.01);
  PreviewAxisState s = pc.rest_state(0.0);
  for (auto _ : state) {
    auto st = pc.step(s, ref);
    benchmark::DoNotOptimize(st);
  }
}
BENCHMARK(BM_PreviewStepOneAxis);

static void BM_LegIk(benchmark::State& state) {
  const auto lim = LegJointLimits::from_reference();
  LegAngles q{0.05, 0.03, -0.5, 1.0, -0.5, -0.03};
  const auto T = leg_forward_kinematics(Foot::Left, q);
  for (auto _ : state) {
    auto r = leg_inverse_kinematics(Foot::Left, T, {}, &lim);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_LegIk);

static void BM_CreateWithDare(benchmark::State& state) {
  for (auto _ : state) {
    auto g = WalkingPatternGenerator::create({});
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_CreateWithDare)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
