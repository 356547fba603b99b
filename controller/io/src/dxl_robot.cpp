#include "darwin/controller/io/dxl_robot.hpp"

#include <algorithm>
#include <thread>
#include <vector>

#include "darwin/protocols/control_table.hpp"

namespace darwin::controller::io {

namespace p = darwin::protocols;

namespace {
// A failed link is final; a missed or corrupt reply is not.
HwStatus failure_status(const hil::TxResult& r) {
  return r.status == hil::TxStatus::LinkError ? HwStatus::LinkLost : HwStatus::BusError;
}
}  // namespace

DxlRobot::DxlRobot(hil::BusMaster& bus, DxlRobotConfig config) : bus_(bus), config_(config) {}

HwResult DxlRobot::connect() {
  connected_ = false;
  const auto power = bus_.write_byte(p::cm730::kId, p::cm730::kDxlPower, 1);
  if (!power.ok())
    return {HwStatus::NoCm730, "CM730 (ID 200) did not accept DXL power on: " + power.message()};
  bus_.write_word(p::cm730::kId, p::cm730::kLedHead, p::cm730::make_color(255, 128, 0));
  std::this_thread::sleep_for(config_.power_on_settle);

  std::string missing;
  servo_count_ = 0;
  for (int id = config_.first_servo; id <= config_.last_servo; ++id) {
    const int i = id - 1;
    std::uint16_t position = 0, cw = 0, ccw = 0;
    const auto r = bus_.read_word(static_cast<std::uint8_t>(id), p::mx28::kPresentPosition, position);
    if (!r.ok()) {
      missing += (missing.empty() ? "" : ", ") + std::to_string(id) + " (" +
                 std::string(p::joint_name(static_cast<std::uint8_t>(id))) + ")";
      continue;
    }
    // Limits are what the firmware will enforce; if they cannot be read, use the full range.
    if (!bus_.read_word(static_cast<std::uint8_t>(id), p::mx28::kCwAngleLimit, cw).ok()) cw = 0;
    if (!bus_.read_word(static_cast<std::uint8_t>(id), p::mx28::kCcwAngleLimit, ccw).ok()) ccw = p::kServoMaxCount;
    if (cw >= ccw) cw = 0, ccw = p::kServoMaxCount;  // wheel/multi-turn settings: no joint limits
    ids_[servo_count_++] = static_cast<std::uint8_t>(id);
    initial_[i] = p::servo_counts_to_radians(position);
    min_count_[i] = cw;
    max_count_[i] = ccw;
    min_rad_[i] = p::servo_counts_to_radians(cw);
    max_rad_[i] = p::servo_counts_to_radians(ccw);
  }
  if (!missing.empty())
    return {HwStatus::MissingServos, "servo(s) not answering after DXL power on: " + missing +
                                         " (check cables, IDs and the 1 Mbps baud)"};

  fsr_present_ = {false, false};
  if (config_.detect_fsr) {
    fsr_present_[0] = bus_.ping(p::fsr::kRightFootId).ok();
    fsr_present_[1] = bus_.ping(p::fsr::kLeftFootId).ok();
  }

  std::vector<p::BulkReadEntry> entries;
  entries.push_back({p::cm730::kId, p::cm730::kBulkReadStart, p::cm730::kBulkReadLength});
  for (int k = 0; k < servo_count_; ++k) entries.push_back({ids_[k], p::mx28::kBulkReadStart, p::mx28::kBulkReadLength});
  if (fsr_present_[1]) entries.push_back({p::fsr::kLeftFootId, p::fsr::kBulkReadStart, p::fsr::kBulkReadLength});
  if (fsr_present_[0]) entries.push_back({p::fsr::kRightFootId, p::fsr::kBulkReadStart, p::fsr::kBulkReadLength});
  if (!bulk_.set_entries(entries)) return {HwStatus::BusError, "cannot encode the bulk read"};
  connected_ = true;
  return {};
}

int DxlRobot::encode_goals(const JointTargets& targets) {
  int n_clamped = 0;
  for (int k = 0; k < servo_count_; ++k) {
    const int i = ids_[k] - 1;
    std::uint16_t goal = p::radians_to_servo_counts(targets.position_rad[i]);
    const std::uint16_t limited = std::clamp(goal, min_count_[i], max_count_[i]);
    if (limited != goal) ++n_clamped;
    std::uint8_t* s = &sync_data_[k * p::mx28::kSyncWriteLength];
    // Layout from D_GAIN: D, I, P, reserved, goal L, goal H.
    s[p::mx28::kDGain - p::mx28::kSyncWriteStart] = targets.d_gain[i];
    s[p::mx28::kIGain - p::mx28::kSyncWriteStart] = targets.i_gain[i];
    s[p::mx28::kPGain - p::mx28::kSyncWriteStart] = targets.p_gain[i];
    s[p::mx28::kReserved29 - p::mx28::kSyncWriteStart] = 0;
    p::write_word(s + (p::mx28::kGoalPosition - p::mx28::kSyncWriteStart), limited);
  }
  return n_clamped;
}

HwResult DxlRobot::write(const JointTargets& targets, int* clamped) {
  if (!connected_) return {HwStatus::NotConnected, "write before connect"};
  const int n_clamped = encode_goals(targets);
  if (clamped) *clamped = n_clamped;
  const auto r = bus_.sync_write(p::mx28::kSyncWriteStart, p::mx28::kSyncWriteLength,
                                 std::span(ids_).first(servo_count_),
                                 std::span(sync_data_).first(servo_count_ * p::mx28::kSyncWriteLength));
  if (!r.ok()) return {failure_status(r), "SYNC_WRITE failed: " + r.message()};
  return {};
}

HwResult DxlRobot::read(RobotState& state) {
  if (!connected_) return {HwStatus::NotConnected, "read before connect"};
  const auto r = bus_.bulk_read(bulk_);
  decode(state);
  if (!r.ok()) return {failure_status(r), "BULK_READ: " + r.message()};
  return {};
}

HwResult DxlRobot::exchange(const JointTargets& targets, RobotState& state, int* clamped,
                            const std::function<void()>& while_waiting) {
  if (!connected_) {
    if (while_waiting) while_waiting();  // the caller's work is due either way
    return {HwStatus::NotConnected, "write before connect"};
  }
  const int n_clamped = encode_goals(targets);
  if (clamped) *clamped = n_clamped;
  hil::TxResult w;
  const auto r = bus_.sync_write_bulk_read(p::mx28::kSyncWriteStart, p::mx28::kSyncWriteLength,
                                           std::span(ids_).first(servo_count_),
                                           std::span(sync_data_).first(servo_count_ * p::mx28::kSyncWriteLength),
                                           bulk_, w, while_waiting);
  decode(state);
  const bool lost = failure_status(w) == HwStatus::LinkLost || failure_status(r) == HwStatus::LinkLost;
  if (!w.ok()) return {lost ? HwStatus::LinkLost : failure_status(w), "SYNC_WRITE failed: " + w.message()};
  if (!r.ok()) return {failure_status(r), "BULK_READ: " + r.message()};
  return {};
}

void DxlRobot::decode(RobotState& state) {
  state.devices_expected = static_cast<int>(bulk_.size());
  state.devices_answered = static_cast<int>(bulk_.answered_count());

  p::Cm730ImuCounts counts;
  std::uint8_t voltage = 0;
  state.imu_valid = bulk_.word(p::cm730::kId, p::cm730::kGyroX, counts.gyro_x) &&
                    bulk_.word(p::cm730::kId, p::cm730::kGyroY, counts.gyro_y) &&
                    bulk_.word(p::cm730::kId, p::cm730::kGyroZ, counts.gyro_z) &&
                    bulk_.word(p::cm730::kId, p::cm730::kAccelX, counts.accel_x) &&
                    bulk_.word(p::cm730::kId, p::cm730::kAccelY, counts.accel_y) &&
                    bulk_.word(p::cm730::kId, p::cm730::kAccelZ, counts.accel_z);
  if (state.imu_valid)
    p::cm730_counts_to_body(counts, state.specific_force_mps2, state.angular_rate_rad_s, config_.imu);
  bulk_.byte(p::cm730::kId, p::cm730::kButton, state.buttons);
  if (bulk_.byte(p::cm730::kId, p::cm730::kVoltage, voltage)) state.voltage_v = p::tenths_to_volts(voltage);

  for (int k = 0; k < servo_count_; ++k) {
    const std::uint8_t id = ids_[k];
    std::uint16_t position = 0, speed = 0, load = 0;
    const bool ok = bulk_.word(id, p::mx28::kPresentPosition, position) && bulk_.word(id, p::mx28::kPresentSpeed, speed) &&
                    bulk_.word(id, p::mx28::kPresentLoad, load);
    state.joint_valid[id - 1] = ok;
    if (!ok) continue;
    state.position_rad[id - 1] = p::servo_counts_to_radians(position);
    state.velocity_rad_s[id - 1] = p::present_speed_to_rad_per_s(speed);
    state.load_fraction[id - 1] = p::present_load_to_fraction(load);
  }

  auto read_foot = [&](std::uint8_t id, bool present, FootReading& foot) {
    foot.present = present;
    foot.valid = false;
    if (!present) return;
    bool ok = true;
    for (int s = 0; s < 4; ++s) {
      std::uint16_t raw = 0;
      ok = ok && bulk_.word(id, static_cast<std::uint8_t>(p::fsr::kFsr1 + 2 * s), raw);
      foot.fsr_newton[s] = p::fsr_to_newtons(raw);
    }
    ok = ok && bulk_.byte(id, p::fsr::kFsrX, foot.cop_x) && bulk_.byte(id, p::fsr::kFsrY, foot.cop_y);
    foot.valid = ok;
  };
  read_foot(p::fsr::kRightFootId, fsr_present_[0], state.right_foot);
  read_foot(p::fsr::kLeftFootId, fsr_present_[1], state.left_foot);
}

HwResult DxlRobot::release() {
  const auto r = bus_.write_byte(p::kBroadcastId, p::mx28::kTorqueEnable, 0);
  if (!r.ok()) return {HwStatus::BusError, "torque off failed: " + r.message()};
  return {};
}

}  // namespace darwin::controller::io
