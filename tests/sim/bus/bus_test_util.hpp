#pragma once
// Helpers for the bus-engine tests: hex literals in, reply packets out, explicit time.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "darwin/protocols/packet.hpp"
#include "darwin/sim/bus/bus.hpp"
#include "darwin/sim/bus/ideal_plant.hpp"

namespace darwin::sim::test {

inline protocols::Bytes H(const std::string& hex) {
  protocols::Bytes out;
  std::size_t i = 0;
  while (i < hex.size()) {
    if (hex[i] == ' ') {
      ++i;
      continue;
    }
    out.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
    i += 2;
  }
  return out;
}

using namespace std::chrono_literals;

class BusTest : public ::testing::Test {
 protected:
  void make(BusConfig config = {}, DarwinOptions options = {}, FaultPlan faults = {}) {
    bus = std::make_unique<Bus>(plant, config, options, std::move(faults));
  }
  void SetUp() override { make(); }

  // Sends `hex` at the current time (then moves the clock 1 ms on) and returns every reply as hex,
  // one string per status packet.
  std::vector<std::string> send(const std::string& hex) { return send_bytes(H(hex)); }
  std::vector<std::string> send_bytes(const protocols::Bytes& bytes) {
    out.clear();
    bus->receive(bytes, now, out);
    last_sent_at = now;
    now += 1ms;
    std::vector<std::string> replies;
    for (const auto& t : out.packets()) replies.push_back(protocols::to_hex(out.bytes(t)));
    return replies;
  }
  // The single reply to `hex` ("" if none; fails if more than one).
  std::string ask(const std::string& hex) {
    const auto r = send(hex);
    EXPECT_LE(r.size(), 1u) << "more than one reply to " << hex;
    return r.empty() ? std::string() : r.front();
  }
  void power_on() { ASSERT_EQ(ask("FF FF C8 04 03 18 01 17"), "FF FF C8 02 00 35"); }

  IdealPlant plant;
  std::unique_ptr<Bus> bus;
  BusOutput out;
  BusTime now{1'000'000'000};
  BusTime last_sent_at{0};
};

}  // namespace darwin::sim::test
