// bench_sim_bus: reply latency of darwin-sim over its pty (request written -> reply fully read), lockstep
// clock, ideal plant. Prints p50 / p99 / max for a 2-byte READ and for the 21-device BULK_READ
// (CM730 30 bytes from 24 + 20 servos x 6 bytes from 36). Not a ctest test; target p99 < 200 us.
// Runs twice: darwin-sim and this client at normal priority, then (if permitted) both under SCHED_FIFO
// (darwin-sim --rt-priority), which keeps other load on the machine from delaying the replies.
//   bench_sim_bus [iterations]
#include <sched.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "darwin/protocols/control_table.hpp"
#include "sim_process.hpp"

using namespace darwin;
using namespace darwin::sim::apptest;

namespace {

struct Figures {
  double p50, p99, max;
};

Figures measure(RawPort& port, const protocols::Bytes& req, std::size_t reply_bytes, int iterations) {
  std::vector<double> us;
  us.reserve(iterations);
  for (int i = 0; i < iterations + 200; ++i) {
    const auto t0 = Clock::now();
    port.write(req);
    const auto got = port.read_n(reply_bytes, 2s);
    const auto t1 = Clock::now();
    if (got.size() != reply_bytes) {
      std::fprintf(stderr, "bench_sim_bus: short reply (%zu of %zu bytes)\n", got.size(), reply_bytes);
      std::exit(1);
    }
    if (i >= 200) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());  // 200 warm-up
  }
  std::sort(us.begin(), us.end());
  auto pct = [&](double p) { return us[std::min(us.size() - 1, static_cast<std::size_t>(p * us.size()))]; };
  return {pct(0.50), pct(0.99), us.back()};
}

bool run(int iterations, bool realtime) {
  std::vector<std::string> extra;
  if (realtime) extra = {"--rt-priority", "50"};
  SimProcess sim(extra);
  RawPort port(sim.link());
  port.write(H("FF FF C8 04 03 18 01 17"));  // DXL power on
  if (port.read_n(6).size() != 6) {
    std::fprintf(stderr, "bench_sim_bus: no reply from darwin-sim\n");
    return false;
  }
  protocols::Bytes read_req, bulk_req;
  protocols::encode_read(read_req, 1, protocols::mx28::kPresentPosition, 2);
  std::vector<protocols::BulkReadEntry> e{{protocols::cm730::kId, protocols::cm730::kBulkReadStart,
                                           protocols::cm730::kBulkReadLength}};
  for (std::uint8_t id = 1; id <= 20; ++id) e.push_back({id, protocols::mx28::kBulkReadStart, protocols::mx28::kBulkReadLength});
  protocols::encode_bulk_read(bulk_req, e);

  const Figures r = measure(port, read_req, 8, iterations);
  const Figures b = measure(port, bulk_req, 36 + 20 * 12, iterations);
  std::printf("darwin-sim over pty, --plant ideal --clock lockstep%s, %d iterations each\n",
              realtime ? ", darwin-sim and client SCHED_FIFO" : ", normal priority", iterations);
  std::printf("  READ 2 bytes (ID 1)         : p50 %7.1f us  p99 %7.1f us  max %8.1f us\n", r.p50, r.p99, r.max);
  std::printf("  BULK_READ 21 devices (276 B): p50 %7.1f us  p99 %7.1f us  max %8.1f us\n", b.p50, b.p99, b.max);
  std::printf("  target p99 < 200 us: %s\n", (r.p99 < 200 && b.p99 < 200) ? "met" : "NOT met");
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 5000;
  if (!run(iterations, false)) return 1;
  sched_param sp{};
  sp.sched_priority = 50;
  if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::printf("(SCHED_FIFO not permitted here: realtime run skipped)\n");
    return 0;
  }
  return run(iterations, true) ? 0 : 1;
}
