// What the lockstep loop costs on top of its physics, in one run on one machine state:
//   1. the ODE plant alone (in this process): µs per 1 ms step and its real-time factor;
//   2. darwin-sim in lockstep (ODE plant) serving a scripted client that does what darwin-walk does
//      every period: one SYNC_WRITE of D, I, P, goal to 20 servos and one BULK_READ of the CM730 plus
//      20 servos (and the same traffic against the ideal plant: transport + emulated firmware alone);
//   3. the full closed loop: darwin-sim --plant ode --clock lockstep and darwin-walk --clock lockstep
//      --walk 0.1,0,0@S as processes, with their CSV logs (as .ci/demo and the closed-loop tests run
//      them) and without. darwin-sim's exit lines give the wall time per period between the first and
//      the last BULK_READ (so start-up -- process spawn, ODE set-up, darwin-walk's 300 ms power-on
//      settle and FSR probes -- is left out) and the physics part of it; the rest is bus, pty,
//      controller and logs.
// Rounds are interleaved and the best of each is reported (part 3: the run with the least time besides
// physics); a shared machine only ever adds time.
// Prints the figures; asserts nothing (speed targets live here, not in unit tests).
//   bench_sim_lockstep [rounds]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"
#include "darwin/protocols/control_table.hpp"
#include "darwin/protocols/darwin_ids.hpp"
#include "darwin/sim/ode/ode_plant.hpp"
#include "sim_process.hpp"

using namespace darwin;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kPeriod = 0.01;
constexpr int kDefaultRounds = 5;
constexpr int kPeriodsPerRound = 300;             // 3 s of simulated time per round (parts 1 and 2)
constexpr double kWalk = 8.0;                     // s of --walk in part 3 (+ 2.5 s start-up, ~0.6 s stop)

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

namespace p = protocols;

// The scripted client: what darwin-walk sends every period.
struct Client {
  std::unique_ptr<hil::SerialLink> link;
  std::unique_ptr<hil::BusMaster> bus;
  std::vector<std::uint8_t> ids, data;
  hil::BulkRead plan;
  int incomplete = 0;

  bool open(const std::string& path) {
    auto opened = hil::SerialLink::open(path);
    if (!opened.link) {
      std::fprintf(stderr, "bench: %s\n", opened.status.message.c_str());
      return false;
    }
    link = std::move(opened.link);
    bus = std::make_unique<hil::BusMaster>(*link);
    bus->write_byte(p::cm730::kId, p::cm730::kDxlPower, 1);
    std::vector<p::BulkReadEntry> entries{{p::cm730::kId, p::cm730::kBulkReadStart, p::cm730::kBulkReadLength}};
    for (std::uint8_t id = p::kFirstServoId; id <= p::kLastServoId; ++id) {
      ids.push_back(id);
      entries.push_back({id, p::mx28::kBulkReadStart, p::mx28::kBulkReadLength});
      const std::uint16_t goal = p::kWalkReadyCounts[id - 1];
      data.insert(data.end(), {0, 0, 32, 0, static_cast<std::uint8_t>(goal & 0xFF), static_cast<std::uint8_t>(goal >> 8)});
    }
    return plan.set_entries(entries);
  }
  void period() {
    bus->sync_write(p::mx28::kSyncWriteStart, p::mx28::kSyncWriteLength, ids, data);
    if (!bus->bulk_read(plan).ok()) ++incomplete;
  }
};

// darwin-sim's exit lines (printed on SIGINT / SIGTERM): "darwin-sim: physics: N steps, X us per step"
// and "darwin-sim: lockstep: N periods, X us wall per period (first to last BULK_READ)".
struct SimFigures {
  double physics_us_step = 0, wall_us_period = 0;
  long steps = 0, periods = 0;
  bool ok() const { return steps > 0 && periods > 0; }
  double rest_us() const { return wall_us_period - 10.0 * physics_us_step; }  // per period, besides physics
};
SimFigures stop_sim(sim::apptest::SimProcess& sim) {
  sim.process().signal(SIGINT);
  sim.process().wait(std::chrono::seconds(10));
  const std::string text = sim.process().stderr_text();
  SimFigures f;
  if (const auto at = text.find("darwin-sim: physics: "); at != std::string::npos)
    std::sscanf(text.c_str() + at, "darwin-sim: physics: %ld steps, %lf us per step", &f.steps, &f.physics_us_step);
  if (const auto at = text.find("darwin-sim: lockstep: "); at != std::string::npos)
    std::sscanf(text.c_str() + at, "darwin-sim: lockstep: %ld periods, %lf us wall", &f.periods, &f.wall_us_period);
  return f;
}

// One closed loop: darwin-walk walking darwin-sim forward for kWalk seconds.
SimFigures closed_loop(bool logs) {
  const auto dir = sim::apptest::make_temp_dir();
  std::vector<std::string> sim_args{"--plant", "ode", "--clock", "lockstep"};
  if (logs) sim_args.insert(sim_args.end(), {"--log", (dir / "truth.csv").string()});
  SimFigures f;
  {
    sim::apptest::SimProcess sim(sim_args, false);
    char walk[64];
    std::snprintf(walk, sizeof walk, "0.1,0,0@%g", kWalk);
    std::vector<std::string> args{"--port", sim.link(), "--clock", "lockstep", "--walk", walk};
    if (logs) args.insert(args.end(), {"--log", (dir / "controller.csv").string()});
    sim::apptest::Process walker(DARWIN_WALK_EXE, args, dir, "darwin-walk");
    const int code = walker.wait_blocking();
    f = stop_sim(sim);
    if (code != 0 || !f.ok()) {
      std::fprintf(stderr, "bench: darwin-walk exit %d: %s%s\n", code, walker.stdout_text().c_str(),
                   walker.stderr_text().c_str());
      f = {};
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : kDefaultRounds;
  std::string err;
  sim::ode::OdePlantConfig cfg;
  auto plant = sim::ode::make_ode_plant(cfg, &err);
  if (!plant) {
    std::fprintf(stderr, "bench: %s\n", err.c_str());
    return 1;
  }
  sim::apptest::SimProcess sim({"--plant", "ode", "--clock", "lockstep"}, false);
  Client client;
  if (!client.open(sim.link())) return 1;
  // The same traffic against the ideal plant: what the pty transport and the emulated firmware cost
  // with (almost) no physics behind them.
  sim::apptest::SimProcess ideal_sim({"--plant", "ideal", "--clock", "lockstep"}, false);
  Client ideal_client;
  if (!ideal_client.open(ideal_sim.link())) return 1;

  double best_plant = 1e9, best_bus = 1e9, best_ideal = 1e9;
  // Of each closed loop, the run with the least time besides physics: other load on the machine slows
  // the physics and the rest independently, so the fastest run overall need not be the cleanest rest.
  SimFigures with_logs, no_logs;
  auto keep_best = [](SimFigures& best, const SimFigures& f) {
    if (f.ok() && (!best.ok() || f.rest_us() < best.rest_us())) best = f;
    return f.ok();
  };
  for (int round = 0; round < rounds; ++round) {
    auto t0 = Clock::now();
    for (int k = 0; k < kPeriodsPerRound; ++k) {
      plant->advance(kPeriod);
      (void)plant->imu();
      for (int i = 0; i < sim::kServoCount; ++i) (void)plant->servo_state(i);
    }
    best_plant = std::min(best_plant, seconds_since(t0));
    t0 = Clock::now();
    for (int k = 0; k < kPeriodsPerRound; ++k) client.period();
    best_bus = std::min(best_bus, seconds_since(t0));
    t0 = Clock::now();
    for (int k = 0; k < kPeriodsPerRound; ++k) ideal_client.period();
    best_ideal = std::min(best_ideal, seconds_since(t0));
    if (!keep_best(with_logs, closed_loop(true)) || !keep_best(no_logs, closed_loop(false))) return 1;
  }
  const SimFigures scripted = stop_sim(sim);

  const double sim_s = kPeriodsPerRound * kPeriod;
  const double plant_us = best_plant / kPeriodsPerRound * 1e6;  // per 10 ms period
  const double bus_us = best_bus / kPeriodsPerRound * 1e6, ideal_us = best_ideal / kPeriodsPerRound * 1e6;
  char solver[64];
  if (cfg.solver == sim::ode::OdeSolver::QuickStep)
    std::snprintf(solver, sizeof solver, "QuickStep %d iterations", cfg.quickstep_iterations);
  else
    std::snprintf(solver, sizeof solver, "dWorldStep");
  std::printf("bench_sim_lockstep: best of %d rounds; us per 10 ms period (10 physics steps of %.0f ms, %s)\n", rounds,
              cfg.step_s * 1e3, solver);
  std::printf("  1 ODE plant alone (in-process, standing):   %5.0f us = 1.00  (%.1f us per step, real-time factor %.1fx)\n",
              plant_us, plant_us / 10.0, sim_s / best_plant);
  std::printf("  2 darwin-sim lockstep, scripted client:     %5.0f us = %.2f  (SYNC_WRITE 20 + BULK_READ 21; physics in darwin-sim %.1f us per step)\n",
              bus_us, bus_us / plant_us, scripted.physics_us_step);
  std::printf("      same traffic, ideal plant (pty + firmware): %3.0f us\n", ideal_us);
  auto loop_lines = [&](const char* name, const SimFigures& f) {
    const double wall = f.wall_us_period, phys = 10.0 * f.physics_us_step;
    std::printf("  3 darwin-walk closed loop, %-14s   %5.0f us = %.2f  (real-time factor %.1fx over %ld periods)\n",
                name, wall, wall / plant_us, 1e4 / wall, f.periods);
    std::printf("      physics (darwin-sim's exit line):       %5.0f us = %.2f  (%.1f us per step)\n", phys, phys / plant_us,
                f.physics_us_step);
    std::printf("      the rest (bus, pty, controller%s):  %5.0f us = %+.1f %% of physics (target <= +10 %%)\n",
                name[0] == 'w' ? ", logs" : "      ", wall - phys, 100.0 * (wall - phys) / phys);
  };
  loop_lines("with logs:", with_logs);
  loop_lines("without logs:", no_logs);
  if (client.incomplete) std::printf("warning: %d bulk reads incomplete\n", client.incomplete);
  return 0;
}
