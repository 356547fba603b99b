#pragma once
// Link and bus settings for the tests that record a bus session (tap / replay): quiet links, and a bus
// master that never retries (a retry would show in the recording) with a reply margin a loaded CI
// machine cannot exceed.
#include <chrono>
#include <string_view>

#include "darwin/hil/bus_master.hpp"
#include "darwin/hil/serial_link.hpp"

namespace darwin::hil::test {

inline SerialOptions quiet() {
  SerialOptions o;
  o.diagnostics = [](std::string_view) {};
  return o;
}

inline BusMasterConfig patient() {
  BusMasterConfig c;
  c.retries = 0;
  c.timing.margin = std::chrono::milliseconds(300);
  return c;
}

}  // namespace darwin::hil::test
