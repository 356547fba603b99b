// libFuzzer target for the faults loader (sim/bus faults.hpp): parse_fault_yaml, the text entry point
// of load_fault_file, must return a plan or throw its one FaultConfigError (one line); any other
// exception, a crash or a sanitizer report is a finding. A plan that loads keeps the ranges
// faults.hpp documents, and a FaultInjector runs it on a status packet. The first line of the text
// also goes through the command-line parsers of the same file (--servo-error ID:ERRORS@T[+D],
// ID=VALUE, error names).
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>

#include "darwin/protocols/packet.hpp"
#include "darwin/sim/bus/faults.hpp"
#include "fuzz_support.hpp"

namespace p = darwin::protocols;
using darwin::sim::FaultConfigError;
using darwin::sim::LinkFaults;

namespace {

constexpr std::uint8_t kInjectable = p::error_bit::kInputVoltage | p::error_bit::kOverheating | p::error_bit::kOverload;

void check_link(const LinkFaults& l) {
  DARWIN_FUZZ_CHECK(l.drop >= 0.0 && l.drop <= 1.0);
  DARWIN_FUZZ_CHECK(l.bit_error_rate >= 0.0 && l.bit_error_rate <= 1.0);
  DARWIN_FUZZ_CHECK(l.delay.count() >= 0 && l.delay <= std::chrono::seconds(60));
}

// Runs `f`, which may throw FaultConfigError with a message (one line for the faults file: the
// command-line parsers quote their argument, which is the caller's); nothing else may leave it.
template <class F>
void guarded(F&& f, bool one_line = false) {
  try {
    f();
  } catch (const FaultConfigError& e) {
    DARWIN_FUZZ_CHECK(one_line ? darwin::fuzz::one_line_message(e.what()) : e.what()[0] != '\0');
  } catch (const std::exception& e) {
    darwin::fuzz::escaped(e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  guarded([&] {
    const darwin::sim::FaultPlan plan = darwin::sim::parse_fault_yaml(text, "faults.yaml");
    check_link(plan.all);
    for (const auto& [id, l] : plan.devices) {
      DARWIN_FUZZ_CHECK(id <= p::kMaxDeviceId);
      check_link(l);
    }
    for (const auto& e : plan.servo_errors) {
      DARWIN_FUZZ_CHECK(e.at_s >= 0.0 && e.at_s <= 1e9 && e.id >= 1 && e.id <= 20);
      DARWIN_FUZZ_CHECK(e.bits != 0 && (e.bits & ~kInjectable) == 0);
      if (e.duration_s) DARWIN_FUZZ_CHECK(*e.duration_s > 0.0 && *e.duration_s <= 1e9);
    }
    for (const auto& c : plan.power_cuts) DARWIN_FUZZ_CHECK(c.at_s >= 0.0 && c.at_s <= 1e9);
    darwin::sim::FaultInjector injector(plan);
    std::array<std::uint8_t, 36> status{0xFF, 0xFF, 1, 32, 0};
    for (const std::uint8_t id : {std::uint8_t{1}, std::uint8_t{200}}) {
      (void)injector.drop(id);
      DARWIN_FUZZ_CHECK(injector.corrupt(id, status) <= 8 * status.size());
      DARWIN_FUZZ_CHECK(injector.delay(id).count() >= 0);
    }
  }, true);
  const std::string_view line = std::string_view(text).substr(0, text.find('\n'));
  guarded([&] {
    const auto ev = darwin::sim::parse_servo_error(line);
    DARWIN_FUZZ_CHECK(ev.id >= 1 && ev.id <= 20);
    DARWIN_FUZZ_CHECK(ev.bits != 0 && (ev.bits & ~kInjectable) == 0 && ev.at_s >= 0.0 && std::isfinite(ev.at_s));
    if (ev.duration_s) DARWIN_FUZZ_CHECK(*ev.duration_s > 0.0);
  });
  guarded([&] {
    const auto [id, v] = darwin::sim::parse_id_value(line);
    DARWIN_FUZZ_CHECK(id <= p::kMaxDeviceId && std::isfinite(v));
  });
  guarded([&] {
    const std::uint8_t bits = darwin::sim::parse_error_bits(line);
    DARWIN_FUZZ_CHECK(bits != 0 && (bits & ~kInjectable) == 0);
  });
  return 0;
}
