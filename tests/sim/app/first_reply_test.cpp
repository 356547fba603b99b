// A new client is answered at once (issue 12 item 3). Hosts that give up ~5 ms after their first
// packet (the ROBOTIS framework's "Fail to connect CM-730!") must find a freshly started darwin-sim
// ready: its pty is watched for the client's open() (inotify), not polled.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "sim_process.hpp"

namespace {

using namespace darwin::sim::apptest;
using namespace std::chrono_literals;

TEST(FirstReply, AFreshSimulatorAnswersItsFirstClientsFirstPacketWithinFiveMilliseconds) {
  constexpr int kStarts = 100;
  std::vector<double> ms;
  for (int i = 0; i < kStarts; ++i) {
    SimProcess sim;  // ideal plant, lockstep: returns when the symlink exists
    RawPort port(sim.link());
    const auto t0 = Clock::now();
    port.write_hex("FF FF C8 02 01 34");  // PING the CM730
    const auto reply = port.read_n(6, 200ms);
    const double t = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    ASSERT_EQ(darwin::protocols::to_hex(reply), "FF FF C8 02 00 35") << "start " << i;
    ms.push_back(t);
  }
  std::sort(ms.begin(), ms.end());
  const auto late = std::count_if(ms.begin(), ms.end(), [](double t) { return t > 5.0; });
  std::printf("[first reply] %d fresh starts: median %.3f ms, 99th %.3f ms, max %.3f ms, %ld over 5 ms\n", kStarts,
              ms[kStarts / 2], ms[kStarts * 99 / 100 - 1], ms.back(), static_cast<long>(late));
  // 100 of 100 on an idle machine (measured, tests/sim/app/README.md); CI shares its two cores with
  // other tests (a descheduled process misses 5 ms whatever it does), so up to five late ones are
  // tolerated here. Polling every 5 ms made about half of them late.
#if defined(__SANITIZE_ADDRESS__)
  // The sanitizer suite (.ci/sanitize) checks memory, not time: instrumented, darwin-sim starts and
  // answers more slowly (median 1.3 ms, 5 over 5 ms, measured), so only the answers are checked there.
  std::printf("[first reply] sanitizer build: the time bounds are not checked\n");
#else
  EXPECT_LE(late, 5);
  EXPECT_LT(ms[kStarts / 2], 1.0);
#endif
}

}  // namespace
