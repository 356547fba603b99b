#pragma once
// FSR foot board (model 0x0154, fw 0x11) at ID 111 (right) / 112 (left), docs/dynamixel-cm730-mx28.md
// §7 (summary docs/hardware.md). Servo-family firmware (DxlFirmware) on the servo rail. FSR1..4 =
// force in mN from the plant's FootSensors; FSR_X / FSR_Y = centre of pressure 0..254 (127 = sole
// centre), 255 when the foot carries no load.
//
// Axis mapping (UNCONFIRMED: the manual's diagram is an image): FSR_X follows the sole's lateral axis
// (y, left positive) over the sole width, FSR_Y the fore-aft axis (x, forward positive) over the sole
// length (0.066 m x 0.105 m, darwin-op-model.md §6.1). The right board is mirrored (254 - value), as
// the framework's FSR tutorial implies.
#include <cstdint>

#include "darwin/sim/bus/dxl_firmware.hpp"
#include "darwin/sim/plant.hpp"

namespace darwin::sim {

struct FsrGeometry {
  double sole_length_m = 0.105;  // fore-aft
  double sole_width_m = 0.066;   // lateral
};

// Centre-of-pressure byte for a coordinate `m` on an axis of length `span_m` centred on 0.
std::uint8_t cop_to_fsr_byte(double m, double span_m, bool mirrored);

class FsrBoard final : public DxlFirmware {
 public:
  FsrBoard(Foot foot, const Plant& plant, const DxlOptions& options = {}, FsrGeometry geometry = {});

  Foot foot() const { return foot_; }
  void update_from_plant();

 protected:
  void on_power_up() override { update_from_plant(); }

 private:
  Foot foot_;
  const Plant& plant_;
  FsrGeometry geometry_;
};

}  // namespace darwin::sim
