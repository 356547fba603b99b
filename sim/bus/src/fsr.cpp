#include "darwin/sim/bus/fsr.hpp"

#include <algorithm>
#include <cmath>

#include "darwin/protocols/units.hpp"

namespace darwin::sim {

namespace p = darwin::protocols;
namespace fsr = darwin::protocols::fsr;

std::uint8_t cop_to_fsr_byte(double m, double span_m, bool mirrored) {
  const double half = span_m / 2.0;
  const double u = std::clamp(m / half, -1.0, 1.0);   // -1 .. 1
  long v = std::lround(127.0 + 127.0 * u);              // 0 .. 254
  if (mirrored) v = 254 - v;
  return static_cast<std::uint8_t>(std::clamp<long>(v, 0, 254));
}

FsrBoard::FsrBoard(Foot foot, const Plant& plant, const DxlOptions& options, FsrGeometry geometry)
    : DxlFirmware(p::fsr_table(), options), foot_(foot), plant_(plant), geometry_(geometry) {
  load_defaults(/*eeprom=*/true, /*ram=*/true);
  // DARwIn set-up (dynamixel-cm730-mx28.md §7, §1.5): IDs 111 / 112, 1 Mbps, return delay 0.
  mem_[p::common::kId] = foot == Foot::Right ? fsr::kRightFootId : fsr::kLeftFootId;
  mem_[p::common::kBaudRate] = 1;
  mem_[p::common::kReturnDelayTime] = 0;
  for (std::uint8_t i = 0; i < 4; ++i) poke_word(static_cast<std::uint8_t>(fsr::kFsr1 + 2 * i), 0);
  mem_[fsr::kFsrX] = mem_[fsr::kFsrY] = fsr::kNoLoad;
}

void FsrBoard::update_from_plant() {
  if (!powered_) return;
  const FootSensors f = plant_.foot(foot_);
  for (std::uint8_t i = 0; i < 4; ++i)
    poke_word(static_cast<std::uint8_t>(fsr::kFsr1 + 2 * i), p::newtons_to_fsr(f.fsr_newton[i]));
  const bool mirrored = foot_ == Foot::Right;
  if (f.loaded) {
    mem_[fsr::kFsrX] = cop_to_fsr_byte(f.cop_y_m, geometry_.sole_width_m, mirrored);
    mem_[fsr::kFsrY] = cop_to_fsr_byte(f.cop_x_m, geometry_.sole_length_m, mirrored);
  } else {
    mem_[fsr::kFsrX] = mem_[fsr::kFsrY] = fsr::kNoLoad;
  }
  mem_[fsr::kPresentVoltage] = p::volts_to_tenths(plant_.supply_voltage_v());
}

}  // namespace darwin::sim
