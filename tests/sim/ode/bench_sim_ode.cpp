// bench_sim_ode: cost of one physics step of the ODE DARwIn-OP and the real-time factor, standing
// and during a sideways push, at the default 1 ms step. Google Benchmark; the counters are
//   s_per_step   - wall-clock time per physics step (UseRealTime: the threaded case sleeps on its pool)
//   realtime_x   - simulated seconds per wall-clock second
// The arguments are the QuickStep iteration count (0 = dWorldStep, the default solver) and
// OdePlantConfig::threads.
#include <benchmark/benchmark.h>

#include <string>

#include "darwin/sim/ode/ode_plant.hpp"

using namespace darwin::sim::ode;

namespace {

OdePlantConfig config(const std::string& scenario, int iterations, int threads) {
  OdePlantConfig c;
  c.scenario_path = default_assets_dir() + "/scenarios/" + scenario;
  c.solver = iterations > 0 ? OdeSolver::QuickStep : OdeSolver::Dantzig;
  if (iterations > 0) c.quickstep_iterations = iterations;
  c.threads = threads;
  return c;
}

void run(benchmark::State& state, const std::string& scenario, double from_s, bool repeat_push) {
  std::string err;
  const int iterations = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  auto plant = make_ode_plant(config(scenario, iterations, threads), &err);
  if (!plant) {
    state.SkipWithError(err.c_str());
    return;
  }
  plant->advance(from_s);
  const double h = plant->config().step_s;
  std::int64_t steps = 0;
  int k = 0;
  for (auto _ : state) {
    // a push every 0.5 s keeps the "during a push" case pushed and moving the whole time
    if (repeat_push && (k++ % 500) == 0) plant->push({0.0, 8.0, 0.0}, {-0.05, 0.0, -0.08}, 0.1);
    plant->advance(h);
    ++steps;
  }
  const double total = static_cast<double>(steps);
  state.counters["s_per_step"] = benchmark::Counter(total, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["realtime_x"] = benchmark::Counter(total * h, benchmark::Counter::kIsRate);
  state.counters["fallen"] = plant->fallen() ? 1 : 0;
}

void BM_Stand(benchmark::State& s) { run(s, "stand.yaml", 0.0, false); }

void BM_Push(benchmark::State& s) { run(s, "push-sideways.yaml", 1.45, true); }

}  // namespace

BENCHMARK(BM_Stand)->ArgsProduct({{0, 10, 20, 30, 60}, {1}})->Args({30, 2})->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Push)->ArgsProduct({{0, 10, 20, 30, 60}, {1}})->Args({30, 2})->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();
BENCHMARK_MAIN();
