// libFuzzer target for the scenario loader (sim/ode parse_scenario, the text entry point of
// load_scenario): any text either loads or comes back as nullopt with its one-line error message; an
// exception leaving the loader, a crash or a sanitizer report is a finding. A scenario that loads
// keeps the promises scenario.hpp makes (20 servo values 0..4095, end time > 0, durations > 0,
// held segments in time order and not overlapping, a unit slope axis, finite numbers throughout).
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>

#include "darwin/sim/ode/scenario.hpp"
#include "fuzz_support.hpp"

using darwin::sim::ode::HoldSegment;
using darwin::sim::ode::Scenario;

namespace {

bool finite(double v) { return std::isfinite(v); }
bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void check_scenario(const Scenario& s) {
  DARWIN_FUZZ_CHECK(finite(s.end_time_s) && s.end_time_s > 0.0);
  for (const int c : s.start_counts) DARWIN_FUZZ_CHECK(c >= 0 && c <= 4095);
  DARWIN_FUZZ_CHECK(std::abs(s.slope_rad) < 45.0 * M_PI / 180.0);
  DARWIN_FUZZ_CHECK(std::abs(s.slope_axis.norm() - 1.0) < 1e-9);
  DARWIN_FUZZ_CHECK(finite(s.extra_trunk_mass_kg) && s.extra_trunk_mass_kg >= 0.0 && finite(s.extra_trunk_mass_position_m));
  for (const auto& p : s.pushes) {
    DARWIN_FUZZ_CHECK(finite(p.start_s) && p.start_s >= 0.0 && finite(p.duration_s) && p.duration_s > 0.0);
    DARWIN_FUZZ_CHECK(finite(p.force_world_n) && finite(p.point_trunk_m));
  }
  for (const auto& b : s.buttons) {
    DARWIN_FUZZ_CHECK(finite(b.start_s) && b.start_s >= 0.0 && finite(b.duration_s) && b.duration_s > 0.0);
    DARWIN_FUZZ_CHECK(b.bits == 1 || b.bits == 2);
  }
  for (std::size_t i = 0; i < s.held.size(); ++i) {
    const HoldSegment& h = s.held[i];
    DARWIN_FUZZ_CHECK(finite(h.start_s) && h.start_s >= 0.0 && finite(h.duration_s) && h.duration_s > 0.0);
    DARWIN_FUZZ_CHECK(finite(h.turn_rad) && std::abs(h.orientation.norm() - 1.0) < 1e-9);
    DARWIN_FUZZ_CHECK(h.move_s > 0.0 && h.move_s <= h.duration_s);
    DARWIN_FUZZ_CHECK(h.ramp_s >= 0.0 && h.ramp_s <= 0.5 * h.move_s + 1e-12);
    DARWIN_FUZZ_CHECK(h.turn_axis >= 0 && h.turn_axis <= 2);
    if (h.height_m) DARWIN_FUZZ_CHECK(*h.height_m > 0.0 && *h.height_m <= 5.0);
    if (i > 0) DARWIN_FUZZ_CHECK(h.start_s >= s.held[i - 1].start_s + s.held[i - 1].duration_s - 1e-9);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string error;
  try {
    const auto s = darwin::sim::ode::parse_scenario(text, "fuzz.yaml", &error);
    if (s) {
      check_scenario(*s);
    } else {
      DARWIN_FUZZ_CHECK(darwin::fuzz::one_line_message(error));
    }
  } catch (const std::exception& e) {
    darwin::fuzz::escaped(e.what());
  }
  return 0;
}
