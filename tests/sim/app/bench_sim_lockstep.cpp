// Real-time factor of the simulated robot: the ODE plant alone, and darwin-sim in lockstep (ODE plant)
// serving a scripted client that does what darwin-walk does every period: one SYNC_WRITE of D, I, P,
// goal to 20 servos and one BULK_READ of the CM730 plus 20 servos. Both in one run, so the ratio
// "bus cost / physics cost" is measured on the same machine state. Prints the figures; asserts nothing
// (speed targets live here, not in unit tests).
#include <algorithm>
#include <chrono>
#include <memory>
#include <cstdio>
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
constexpr int kRounds = 7;
constexpr int kPeriodsPerRound = 300;  // 3 s of simulated time per round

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

}  // namespace


int main() {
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

  // Interleaved rounds on the same machine state; the best round of each side is reported, which
  // filters out the other processes of a shared machine.
  double best_plant = 1e9, best_bus = 1e9, best_ideal = 1e9;
  for (int round = 0; round < kRounds; ++round) {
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
  }
  const double sim_s = kPeriodsPerRound * kPeriod;
  const double us_step = best_plant / (sim_s / cfg.step_s) * 1e6;
  const double us_period_plant = best_plant / kPeriodsPerRound * 1e6, us_period_bus = best_bus / kPeriodsPerRound * 1e6;
  std::printf("ODE plant alone:        %.1f us per 1 ms physics step (%d QuickStep iterations), real-time factor %.1fx\n",
              us_step, cfg.quickstep_iterations, sim_s / best_plant);
  std::printf("darwin-sim over a pty:  %.0f us per 10 ms period (SYNC_WRITE 20 + BULK_READ 21), real-time factor %.1fx\n",
              us_period_bus, sim_s / best_bus);
  std::printf("bus cost on top of physics: %+.1f %% (target <= 10 %%); target real-time factor >= 30x\n",
              100.0 * (us_period_bus / us_period_plant - 1.0));
  std::printf("of which transport + emulated firmware (same traffic, ideal plant): %.0f us per period\n",
              best_ideal / kPeriodsPerRound * 1e6);
  if (client.incomplete) std::printf("warning: %d bulk reads incomplete\n", client.incomplete);
  return 0;
}
