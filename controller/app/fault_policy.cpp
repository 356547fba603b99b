#include "fault_policy.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "darwin/protocols/darwin_ids.hpp"

namespace darwin::controller::app {

namespace {
constexpr std::uint8_t kVoltage = 0x01, kOverheat = 0x04, kOverload = 0x20;
}  // namespace

std::string validate(const FaultParams& p) {
  if (p.bus_failures < 1) return "safety.max_consecutive_bus_failures must be >= 1";
  if (!(p.max_joint_step > 0 && p.max_gyro_step > 0 && p.max_accel_step > 0)) return "safety.max_*_step must be positive";
  if (p.hold_periods < 0) return "safety.hold_periods must be >= 0";
  if (p.alarm_replies < 1) return "safety.alarm_replies must be >= 1";
  if (!(p.alarm_torque_limit > 0 && p.alarm_torque_limit <= 1)) return "safety.alarm_torque_limit must be in (0, 1]";
  if (!(p.alarm_gain_scale > 0 && p.alarm_gain_scale <= 1)) return "safety.alarm_gain_scale must be in (0, 1]";
  return {};
}

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::None: return "none";
    case FaultKind::BusFailing: return "bus failing";
    case FaultKind::ServoAlarm: return "servo alarm";
    case FaultKind::PowerLost: return "DXL power lost";
    case FaultKind::LinkLost: return "link lost";
  }
  return "?";
}

void FaultPolicy::latch(FaultKind kind, int exit_code, std::string reason, bool now) {
  // The first fault names the run's end; a later, worse one (it must stop at once) still stops it.
  if (verdict_.kind == FaultKind::None) {
    verdict_.kind = kind;
    verdict_.exit_code = exit_code;
    verdict_.reason = std::move(reason);
  } else if (now && !verdict_.stop_now) {
    verdict_.kind = kind;
    verdict_.exit_code = exit_code;
    verdict_.reason += "; then " + reason;
  }
  verdict_.stop_walking = true;
  verdict_.stop_now = verdict_.stop_now || now;
}

const FaultVerdict& FaultPolicy::update(const io::HwResult& result, io::RobotState& state) {
  verdict_.recover_servo = -1;
  for (int i = 0; i < io::kJoints; ++i) {
    const bool seen = joint_age_[i] < (1 << 20);
    if (state.joint_valid[i] && seen &&
        std::abs(state.position_rad[i] - last_position_[i]) > params_.max_joint_step * (joint_age_[i] + 1)) {
      state.joint_valid[i] = false;
      ++counts_.implausible;
    }
    if (state.joint_valid[i]) {
      last_position_[i] = state.position_rad[i];
      joint_age_[i] = 0;
    } else {
      if (seen) state.position_rad[i] = last_position_[i];
      if (joint_age_[i] < (1 << 20)) ++joint_age_[i];
    }
  }
  if (state.imu_valid) {
    const auto step = [](const protocols::BodyVector& a, const protocols::BodyVector& b) {
      return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
    };
    if (imu_seen_ && (step(state.angular_rate_rad_s, last_rate_) > params_.max_gyro_step ||
                      step(state.specific_force_mps2, last_force_) > params_.max_accel_step)) {
      state.imu_valid = false;
      ++counts_.implausible;
    } else {
      last_rate_ = state.angular_rate_rad_s, last_force_ = state.specific_force_mps2, imu_seen_ = true;
    }
  }
  if (result.status == io::HwStatus::LinkLost) {
    latch(FaultKind::LinkLost, 6, "lost the robot: " + result.message, true);
    return verdict_;
  }
  const bool partial = !result.ok() || state.devices_answered < state.devices_expected;
  if (partial) ++counts_.stale_periods;
  if (!state.imu_valid) ++counts_.imu_stale;
  for (int i = 0; i < io::kJoints; ++i) counts_.servo_stale[i] += !state.joint_valid[i];

  // No reply at all, or none from the CM730 (the IMU: without it the fall detector is blind).
  const bool failed = !result.ok() && (state.devices_answered == 0 || !state.cm730_valid);
  if (failed) {
    ++counts_.failed_periods;
    if (++failure_run_ > counts_.longest_failure_run) counts_.longest_failure_run = failure_run_;
    if (failure_run_ == params_.bus_failures)
      latch(FaultKind::BusFailing, 6,
            "bus failing: " + std::to_string(failure_run_) + " periods in a row without " +
                (state.devices_answered == 0 ? "any reply" : "the CM730") + " (" + result.message + ")",
            false);
  } else {
    failure_run_ = 0;
  }

  if (state.cm730_valid && !state.dxl_power) {
    latch(FaultKind::PowerLost, 4, "DXL power lost (CM730 DXL_POWER reads 0): stopped commanding", true);
    return verdict_;
  }

  for (int i = 0; i < io::kJoints; ++i) {
    if (!state.joint_valid[i]) continue;  // no reply: the run of alarm replies is neither broken nor extended
    const std::uint8_t bits = state.servo_error[i] & (kVoltage | kOverheat | kOverload);
    alarm_run_[i] = bits ? alarm_run_[i] + 1 : 0;
    if (alarm_run_[i] < params_.alarm_replies || alarmed_[i]) continue;
    alarmed_[i] = true;
    std::string what;
    if (bits & kOverload) what = "overload";
    if (bits & kOverheat) what += what.empty() ? "overheating" : "+overheating";
    if (bits & kVoltage) what += what.empty() ? "input voltage" : "+input voltage";
    const int id = i + 1;
    std::string line = "servo " + std::to_string(id) + " (" + std::string(protocols::joint_name(static_cast<std::uint8_t>(id))) +
                       ") reports " + what;
    // Overload and overheating are in the MX-28's default ALARM_SHUTDOWN mask: its torque is gone.
    if (bits & (kOverheat | kOverload)) {
      gain_scale_[i] = params_.alarm_gain_scale;
      if (verdict_.recover_servo < 0) verdict_.recover_servo = i;
      line += ": torque limit restored to " + std::to_string(static_cast<int>(100 * params_.alarm_torque_limit)) +
              " %, P gain scaled by " + std::to_string(params_.alarm_gain_scale).substr(0, 4);
    }
    latch(FaultKind::ServoAlarm, 4, line, false);
  }
  return verdict_;
}

}  // namespace darwin::controller::app
