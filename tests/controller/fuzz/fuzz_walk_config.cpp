// libFuzzer target for darwin-walk's configuration loader (controller/app parse_walk_config, the text
// entry point of load_walk_config) and the range checks after it (validate), as darwin-walk runs
// them: any text either loads or comes back as its one-line error message; an exception leaving the
// loader, a crash or a sanitizer report is a finding. A configuration that loads has finite numbers
// where it has numbers (non-finite ones are refused at load).
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_support.hpp"
#include "walk_config.hpp"

using darwin::controller::app::WalkConfig;

namespace {

void check_config(const WalkConfig& c) {
  const auto& g = c.generator;
  for (const double v : {g.preview.model.period, g.preview.model.com_height, g.preview.horizon, g.preview.q_error,
                         g.preview.r_input, g.planner.timing.single_support, g.planner.timing.double_support,
                         g.swing.lift_height, g.planner.limits.max_turn, c.stall_torque, c.no_load_speed,
                         c.velocity_lead_gain, c.max_goal_rate, c.fall_tilt_rad, c.stop_timeout,
                         c.tilt_filter_time_constant, c.startup_move_time, c.startup_settle_time})
    DARWIN_FUZZ_CHECK(std::isfinite(v));
  for (const double v : c.upper_body_pose_rad) DARWIN_FUZZ_CHECK(std::isfinite(v));
  DARWIN_FUZZ_CHECK(c.buttons.mode_bit >= 0 && c.buttons.mode_bit <= 7 && c.buttons.start_bit >= 0 &&
                    c.buttons.start_bit <= 7 && !c.buttons.modes.empty());
  DARWIN_FUZZ_CHECK(c.imu.accel_z_sign == 1 || c.imu.accel_z_sign == -1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    WalkConfig config;
    const std::string error = darwin::controller::app::parse_walk_config(text, "fuzz.yaml", config);
    if (!error.empty()) {
      DARWIN_FUZZ_CHECK(darwin::fuzz::one_line_message(error));
      return 0;
    }
    check_config(config);
    const std::string invalid = darwin::controller::app::validate(config);
    DARWIN_FUZZ_CHECK(invalid.empty() || darwin::fuzz::one_line_message(invalid));
  } catch (const std::exception& e) {
    darwin::fuzz::escaped(e.what());
  }
  return 0;
}
