#include "darwin/controller/io/dxl_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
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

namespace {

// The alarm bits of a status packet's ERROR byte: conditions of the servo, not of the packet.
constexpr std::uint8_t kAlarmBits = 0x01 | 0x04 | 0x20;

std::string alarm_names(std::uint8_t bits) {
  std::string s;
  auto add = [&s](const char* name) { s += (s.empty() ? "" : "+") + std::string(name); };
  if (bits & 0x01) add("input voltage");
  if (bits & 0x04) add("overheating");
  if (bits & 0x20) add("overload");
  return s;
}

std::string servo_name(int id) {
  return std::to_string(id) + " (" + std::string(p::joint_name(static_cast<std::uint8_t>(id))) + ")";
}

void append(std::string& list, const std::string& item) { list += (list.empty() ? "" : "; ") + item; }

}  // namespace

HwResult DxlRobot::connect() {
  connected_ = false;
  report_ = {};
  const auto power = bus_.write_byte(p::cm730::kId, p::cm730::kDxlPower, 1);
  if (!power.ok())
    return {HwStatus::NoCm730, "CM730 (ID 200) did not accept DXL power on: " + power.message()};
  // Orange, as the ROBOTIS framework does at connect: "checking".
  bus_.write_word(p::cm730::kId, p::cm730::kLedHead, p::cm730::make_color(255, 128, 0));
  std::this_thread::sleep_for(config_.power_on_settle);

  const StartupChecks& checks = config_.checks;
  std::string missing, failed;
  servo_count_ = 0;
  for (int id = config_.first_servo; id <= config_.last_servo; ++id) {
    const int i = id - 1;
    const auto sid = static_cast<std::uint8_t>(id);
    std::uint16_t position = 0, cw = 0, ccw = 0;
    const auto r = bus_.read_word(sid, p::mx28::kPresentPosition, position);
    if (!r.ok()) {
      append(missing, servo_name(id));
      continue;
    }
    if (checks.enabled) {
      // MODEL_NUMBER L/H and VERSION in one read; its ERROR byte carries the servo's alarm bits.
      std::array<std::uint8_t, 3> head{};
      const auto m = bus_.read(sid, p::common::kModelNumber, head);
      const std::uint8_t alarms = static_cast<std::uint8_t>((r.error | m.error) & kAlarmBits);
      if (alarms) append(failed, "servo " + servo_name(id) + " reports " + alarm_names(alarms));
      if (!m.ok()) {
        append(failed, "servo " + servo_name(id) + ": cannot read its model number: " + m.message());
      } else {
        const std::uint16_t model = static_cast<std::uint16_t>(head[0] | (head[1] << 8));
        report_.min_servo_firmware = std::min(report_.min_servo_firmware, head[2]);
        report_.max_servo_firmware = std::max(report_.max_servo_firmware, head[2]);
        if (model != checks.servo_model)
          append(failed, "servo " + servo_name(id) + " is model " + std::to_string(model) + " (" +
                             std::string(p::model_name(model)) + "), expected " + std::to_string(checks.servo_model) +
                             " (" + std::string(p::model_name(checks.servo_model)) + ")");
        else if (head[2] < checks.min_servo_firmware)
          append(failed, "servo " + servo_name(id) + " has firmware " + std::to_string(head[2]) + ", below " +
                             std::to_string(checks.min_servo_firmware));
      }
    }
    // Limits are what the firmware will enforce; if they cannot be read, use the full range.
    if (!bus_.read_word(sid, p::mx28::kCwAngleLimit, cw).ok()) cw = 0;
    if (!bus_.read_word(sid, p::mx28::kCcwAngleLimit, ccw).ok()) ccw = p::kServoMaxCount;
    if (cw >= ccw) cw = 0, ccw = p::kServoMaxCount;  // wheel/multi-turn settings: no joint limits
    ids_[servo_count_++] = sid;
    initial_[i] = p::servo_counts_to_radians(position);
    min_count_[i] = cw;
    max_count_[i] = ccw;
    min_rad_[i] = p::servo_counts_to_radians(cw);
    max_rad_[i] = p::servo_counts_to_radians(ccw);
  }
  report_.servos = servo_count_;
  if (!missing.empty()) {
    bus_.write_word(p::cm730::kId, p::cm730::kLedHead, p::cm730::make_color(255, 0, 0));
    return {HwStatus::MissingServos, "servo(s) not answering after DXL power on: " + missing +
                                         " (check cables, IDs and the 1 Mbps baud)"};
  }
  if (checks.enabled) append(failed, check_cm730());
  if (!failed.empty()) {
    bus_.write_word(p::cm730::kId, p::cm730::kLedHead, p::cm730::make_color(255, 0, 0));
    return {HwStatus::FailedCheck, "start-up check failed: " + failed};
  }

  fsr_present_ = {false, false};
  if (config_.detect_fsr) {
    fsr_present_[0] = bus_.ping(p::fsr::kRightFootId).ok();
    fsr_present_[1] = bus_.ping(p::fsr::kLeftFootId).ok();
  }
  report_.fsr_right = fsr_present_[0], report_.fsr_left = fsr_present_[1];

  std::vector<p::BulkReadEntry> entries;
  entries.push_back({p::cm730::kId, p::cm730::kBulkReadStart, p::cm730::kBulkReadLength});
  for (int k = 0; k < servo_count_; ++k) entries.push_back({ids_[k], p::mx28::kBulkReadStart, p::mx28::kBulkReadLength});
  if (fsr_present_[1]) entries.push_back({p::fsr::kLeftFootId, p::fsr::kBulkReadStart, p::fsr::kBulkReadLength});
  if (fsr_present_[0]) entries.push_back({p::fsr::kRightFootId, p::fsr::kBulkReadStart, p::fsr::kBulkReadLength});
  if (!bulk_.set_entries(entries)) return {HwStatus::BusError, "cannot encode the bulk read"};
  connected_ = true;
  return {};
}

std::string DxlRobot::check_cm730() {
  const StartupChecks& checks = config_.checks;
  std::string failed;
  std::array<std::uint8_t, 3> head{};
  if (const auto r = bus_.read(p::cm730::kId, p::common::kModelNumber, head); !r.ok()) {
    append(failed, "CM730: cannot read its model number: " + r.message());
  } else {
    report_.cm730_model = static_cast<std::uint16_t>(head[0] | (head[1] << 8));
    report_.cm730_firmware = head[2];
    if (report_.cm730_model != checks.cm730_model)
      append(failed, "ID 200 is model " + std::to_string(report_.cm730_model) + " (" +
                         std::string(p::model_name(report_.cm730_model)) + "), expected " +
                         std::to_string(checks.cm730_model) + " (" + std::string(p::model_name(checks.cm730_model)) + ")");
  }
  std::uint8_t tenths = 0;
  if (const auto r = bus_.read_byte(p::cm730::kId, p::cm730::kVoltage, tenths); !r.ok()) {
    append(failed, "CM730: cannot read the supply voltage: " + r.message());
  } else {
    report_.voltage_v = p::tenths_to_volts(tenths);
    if (report_.voltage_v < checks.min_voltage_v) {
      char line[96];
      std::snprintf(line, sizeof line, "supply voltage %.1f V is below %.1f V (charge or plug in the supply)",
                    report_.voltage_v, checks.min_voltage_v);
      append(failed, line);
    }
  }
  return failed;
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
  state.cm730_valid = bulk_.byte(p::cm730::kId, p::cm730::kButton, state.buttons);
  if (std::uint8_t power = 1; bulk_.byte(p::cm730::kId, p::cm730::kDxlPower, power)) state.dxl_power = power != 0;
  {
    std::uint16_t head = 0, eye = 0;
    std::uint8_t panel = 0;
    if (bulk_.byte(p::cm730::kId, p::cm730::kLedPanel, panel) && bulk_.word(p::cm730::kId, p::cm730::kLedHead, head) &&
        bulk_.word(p::cm730::kId, p::cm730::kLedEye, eye))
      state.indicators = {panel, head, eye};
  }
  if (bulk_.byte(p::cm730::kId, p::cm730::kVoltage, voltage)) state.voltage_v = p::tenths_to_volts(voltage);

  for (int k = 0; k < servo_count_; ++k) {
    const std::uint8_t id = ids_[k];
    std::uint16_t position = 0, speed = 0, load = 0;
    const bool ok = bulk_.word(id, p::mx28::kPresentPosition, position) && bulk_.word(id, p::mx28::kPresentSpeed, speed) &&
                    bulk_.word(id, p::mx28::kPresentLoad, load);
    state.joint_valid[id - 1] = ok;
    const int entry = bulk_.index_of(id);
    state.servo_error[id - 1] = ok && entry >= 0 ? bulk_.entry(static_cast<std::size_t>(entry)).error : 0;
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

HwResult DxlRobot::set_indicators(const Indicators& indicators) {
  std::array<std::uint8_t, 5> data{indicators.panel};
  p::write_word(&data[1], indicators.head);
  p::write_word(&data[3], indicators.eye);
  const auto r = bus_.write(p::cm730::kId, p::cm730::kLedPanel, data);
  if (!r.ok()) return {failure_status(r), "LED write failed: " + r.message()};
  return {};
}

HwResult DxlRobot::set_torque_limit(int index, double fraction) {
  const auto limit = static_cast<std::uint16_t>(std::lround(std::clamp(fraction, 0.0, 1.0) * 1023.0));
  const auto r = bus_.write_word(static_cast<std::uint8_t>(index + 1), p::mx28::kTorqueLimit, limit);
  if (!r.ok()) return {failure_status(r), "TORQUE_LIMIT write failed: " + r.message()};
  return {};
}

HwResult DxlRobot::release() {
  const auto r = bus_.write_byte(p::kBroadcastId, p::mx28::kTorqueEnable, 0);
  if (!r.ok()) return {HwStatus::BusError, "torque off failed: " + r.message()};
  return {};
}

}  // namespace darwin::controller::io
