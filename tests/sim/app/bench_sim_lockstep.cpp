// Real-time factor of the simulated robot: the ODE plant alone, and darwin-sim in lockstep (ODE plant)
// serving a scripted client that does what darwin-walk does every period: one SYNC_WRITE of D, I, P,
// goal to 20 servos and one BULK_READ of the CM730 plus 20 servos. Both in one run, so the ratio
// "bus cost / physics cost" is measured on the same machine state. Prints the figures; asserts nothing
// (speed targets live here, not in unit tests).
#include <chrono>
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
constexpr int kPeriods = 2000;  // 20 s of simulated time

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double plant_alone(double& us_per_step) {
  std::string err;
  sim::ode::OdePlantConfig cfg;
  auto plant = sim::ode::make_ode_plant(cfg, &err);
  if (!plant) {
    std::fprintf(stderr, "bench: %s\n", err.c_str());
    return 0;
  }
  const auto t0 = Clock::now();
  for (int k = 0; k < kPeriods; ++k) {
    plant->advance(kPeriod);
    (void)plant->imu();
    for (int i = 0; i < sim::kServoCount; ++i) (void)plant->servo_state(i);
  }
  const double wall = seconds_since(t0);
  us_per_step = wall / (kPeriods * kPeriod / cfg.step_s) * 1e6;
  return kPeriods * kPeriod / wall;
}

double over_the_bus(double& us_per_period) {
  sim::apptest::SimProcess sim({"--plant", "ode", "--clock", "lockstep"}, false);
  auto opened = hil::SerialLink::open(sim.link());
  if (!opened.link) {
    std::fprintf(stderr, "bench: %s\n", opened.status.message.c_str());
    return 0;
  }
  hil::BusMaster bus(*opened.link);
  namespace p = protocols;
  bus.write_byte(p::cm730::kId, p::cm730::kDxlPower, 1);
  std::vector<std::uint8_t> ids;
  std::vector<p::BulkReadEntry> entries{{p::cm730::kId, p::cm730::kBulkReadStart, p::cm730::kBulkReadLength}};
  std::vector<std::uint8_t> data;
  for (std::uint8_t id = p::kFirstServoId; id <= p::kLastServoId; ++id) {
    ids.push_back(id);
    entries.push_back({id, p::mx28::kBulkReadStart, p::mx28::kBulkReadLength});
    const std::uint16_t goal = p::kWalkReadyCounts[id - 1];
    data.insert(data.end(), {0, 0, 32, 0, static_cast<std::uint8_t>(goal & 0xFF), static_cast<std::uint8_t>(goal >> 8)});
  }
  hil::BulkRead plan(entries);
  int incomplete = 0;
  double sync_s = 0;
  const auto t0 = Clock::now();
  for (int k = 0; k < kPeriods; ++k) {
    const auto ts = Clock::now();
    bus.sync_write(p::mx28::kSyncWriteStart, p::mx28::kSyncWriteLength, ids, data);
    sync_s += seconds_since(ts);
    if (!bus.bulk_read(plan).ok()) ++incomplete;
  }
  const double wall = seconds_since(t0);
  std::printf("client time in SYNC_WRITE: %.0f us per period\n", sync_s / kPeriods * 1e6);
  if (incomplete) std::fprintf(stderr, "bench: %d bulk reads incomplete\n", incomplete);
  us_per_period = wall / kPeriods * 1e6;
  return kPeriods * kPeriod / wall;
}

}  // namespace

int main() {
  double us_step = 0, us_period = 0;
  const double rtf_plant = plant_alone(us_step);
  const double rtf_bus = over_the_bus(us_period);
  const double plant_us_per_period = us_step * kPeriod / 0.001;
  std::printf("ODE plant alone:        %.1f us per 1 ms physics step, real-time factor %.1fx\n", us_step, rtf_plant);
  std::printf("darwin-sim over a pty:  %.0f us per 10 ms period (SYNC_WRITE 20 + BULK_READ 21), real-time factor %.1fx\n",
              us_period, rtf_bus);
  std::printf("bus cost on top of physics: %+.1f %% (target <= 10 %%); target real-time factor >= 30x\n",
              100.0 * (us_period / plant_us_per_period - 1.0));
  return rtf_plant > 0 && rtf_bus > 0 ? 0 : 1;
}
