#pragma once
// MX-28 velocity lag, fed forward. The firmware's P loop drives the motor with duty
// u = P e / (2 pi) (e the goal error in rad) and the motor at duty u turns at most u w0 (w0 the
// no-load speed, where back-EMF cancels the supply), so even unloaded a servo that follows a goal
// moving at dq runs e = 2 pi dq / (P w0) behind it: tau = 2 pi / (P w0) = 17 ms at P = 64 and 55 rpm
// (data sheet, 12 V). That is ~0.07 rad at the swing knee's 4 rad/s, and it makes the swing foot
// follow its plan ~17 ms late. Each leg goal leads its plan by gain * tau_j * dq_j, dq from the
// planned angles of this tick and the two before it (second-order backward difference, exact for a
// parabola, so no half-period delay). The load torques are compliance.hpp's, not this.
#include <array>
#include <cstdint>
#include <numbers>
#include <string>

#include "darwin/controller/leg_kinematics.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

namespace darwin::controller {

struct ServoLagParams {
  double gain = 0.0;                                   // 0 disables, 1 = the full model
  std::array<double, kLegJointCount> time_constant{};  // tau per IK joint (s), both legs
  double max_offset = 0.2;                             // rad per joint
};
std::string validate(const ServoLagParams& p);  // empty when valid

// tau of an MX-28 at P gain register p_gain and no-load speed (rad/s).
inline double mx28_velocity_lag(double p_gain, double no_load_speed) {
  return 2.0 * std::numbers::pi / (p_gain * no_load_speed);
}

struct LegOffsets {
  LegAngles left{}, right{};  // IK convention (rad)
};

class ServoLagCompensator {
 public:
  explicit ServoLagCompensator(const ServoLagParams& params = {}) : params_(params) {}
  void reset() { history_ = 0; }
  // Goal offsets for `out` (ticks in order; a tick that does not follow the previous one restarts
  // the history, and offsets are zero until two ticks are known). No allocation.
  LegOffsets update(const TickOutput& out, double period);

 private:
  ServoLagParams params_;
  LegAngles left_[2]{}, right_[2]{};  // [0] the previous tick, [1] the one before
  std::int64_t last_tick_ = 0;
  int history_ = 0;
};

}  // namespace darwin::controller
