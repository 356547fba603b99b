#include "darwin/controller/servo_lag.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::controller {

std::string validate(const ServoLagParams& p) {
  if (!std::isfinite(p.gain) || p.gain < 0 || p.gain > 2) return "servo lag: gain must be in [0, 2]";
  for (double t : p.time_constant)
    if (!std::isfinite(t) || t < 0 || t > 0.5) return "servo lag: time constants must be within [0, 0.5] s";
  if (!std::isfinite(p.max_offset) || p.max_offset < 0) return "servo lag: max_offset must be >= 0";
  return {};
}

LegOffsets ServoLagCompensator::update(const TickOutput& out, double period) {
  LegOffsets o;
  if (history_ > 0 && out.tick != last_tick_ + 1) history_ = 0;
  if (history_ >= 2 && period > 0) {
    auto lead = [&](const LegAngles& q, const LegAngles (&past)[2], LegAngles& dst) {
      for (int j = 0; j < kLegJointCount; ++j) {
        const double rate = (3 * q[j] - 4 * past[0][j] + past[1][j]) / (2 * period);
        dst[j] = std::clamp(params_.gain * params_.time_constant[j] * rate, -params_.max_offset, params_.max_offset);
      }
    };
    lead(out.left_leg, left_, o.left);
    lead(out.right_leg, right_, o.right);
  }
  left_[1] = left_[0], right_[1] = right_[0];
  left_[0] = out.left_leg, right_[0] = out.right_leg;
  last_tick_ = out.tick;
  history_ = std::min(history_ + 1, 2);
  return o;
}

}  // namespace darwin::controller
