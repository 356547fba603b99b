#pragma once
// FaultPolicy: what darwin-walk does when the bus or a servo misbehaves (controller/app/README.md,
// "Fault policy"). A pure state machine fed once per period with the exchange's result and what it
// read; WalkLoop acts on its verdict. Never throws, never allocates after construction.
//
//   fault                                   reaction (verdict)                                exit
//   a device's reply lost, late or corrupt  keep its last good values (the loop skips the     -
//   (or a reading that cannot be true)      feedback that needs them), count it, keep timing
//   no reply at all, or the CM730 (IMU)     stop walking: no new step, finish this one open   6, once standing
//   missing, `bus_failures` periods in a    loop from the plan, stand, hold (commands still
//   row                                     reach the servos)
//   servo alarm: overload or overheating    stop walking (as above); the servo's torque limit 4, once standing
//   (the firmware cut its torque)           restored to `alarm_torque_limit` and its P gain
//                                           scaled by `alarm_gain_scale`, so the leg holds
//   servo alarm: input voltage              stop walking (as above)                           4, once standing
//   DXL power lost (CM730 DXL_POWER = 0)    stop commanding at once                           4, at once
//   link gone (port error)                  nothing more can be sent                          6, at once
#include <array>
#include <cstdint>
#include <string>

#include "darwin/controller/io/robot.hpp"

namespace darwin::controller::app {

struct FaultParams {
  int bus_failures = 10;             // periods in a row without any reply (or without the CM730)
  // A reading that passed the checksum but cannot be true (two bit errors can cancel in the 8-bit
  // sum) is dropped like a lost one: a servo position further than this per period from its last
  // good value (the MX-28 turns at most ~6 rad/s), a gyro or accelerometer step larger than these.
  double max_joint_step = 0.2;       // rad per period
  double max_gyro_step = 4.0;        // rad/s per period
  double max_accel_step = 30.0;      // m/s^2 per period
  // An alarm counts once this many replies of the servo in a row carry it: a real condition is in
  // every status packet, a bit error that slipped past the checksum is in one.
  int alarm_replies = 3;
  int hold_periods = 0;              // periods a servo's last good position may stand in for the encoder feedback
  double alarm_torque_limit = 0.5;   // fraction of max torque given back to an alarmed servo
  double alarm_gain_scale = 0.5;     // its P gain from then on
};
// "" when valid, else what is wrong.
std::string validate(const FaultParams& p);

enum class FaultKind : std::uint8_t { None, BusFailing, ServoAlarm, PowerLost, LinkLost };
const char* to_string(FaultKind k);

struct FaultVerdict {
  FaultKind kind = FaultKind::None;  // the first fault that ended the walk (latched)
  bool stop_walking = false;         // finish the step and stand, then end with exit_code
  bool stop_now = false;             // end the run at once, nothing more is sent
  int exit_code = 0;
  std::string reason;                // one line: what happened, naming the device
  // Servo index (ID - 1) that raised an alarm this period, to be given its torque back; -1 if none.
  int recover_servo = -1;
};

struct FaultCounts {
  long stale_periods = 0;      // periods in which at least one device did not answer
  long failed_periods = 0;     // periods without any reply (or without the CM730)
  std::array<long, io::kJoints> servo_stale{};  // per servo: periods without its reply
  long imu_stale = 0;
  long implausible = 0;        // readings dropped as impossible (see FaultParams)
  int longest_failure_run = 0;
};

class FaultPolicy {
 public:
  explicit FaultPolicy(const FaultParams& params) : params_(params) {}

  // One period: the exchange's result and the state it read (updated even on failure). Readings that
  // cannot be true are marked invalid in `state`; a servo that did not answer (or was dropped) gets its
  // last good position back, so `state` holds the latest believable value of everything.
  const FaultVerdict& update(const io::HwResult& result, io::RobotState& state);
  // Periods since servo `index` last gave a good reading (0: this period). Feedback that needs the
  // encoders uses them while this is <= hold_periods.
  int joint_age(int index) const { return joint_age_[index]; }
  bool joint_fresh(int index) const { return joint_age_[index] <= params_.hold_periods; }
  const FaultVerdict& verdict() const { return verdict_; }
  const FaultCounts& counts() const { return counts_; }
  // P gain scale of servo `index` (1, or alarm_gain_scale once it raised an alarm).
  double gain_scale(int index) const { return gain_scale_[index]; }

 private:
  void latch(FaultKind kind, int exit_code, std::string reason, bool now);
  FaultParams params_;
  FaultVerdict verdict_;
  FaultCounts counts_;
  int failure_run_ = 0;
  std::array<double, io::kJoints> gain_scale_ = [] {
    std::array<double, io::kJoints> a{};
    a.fill(1.0);
    return a;
  }();
  std::array<bool, io::kJoints> alarmed_{};
  std::array<int, io::kJoints> alarm_run_{};  // replies in a row with alarm bits
  std::array<double, io::kJoints> last_position_{};
  std::array<int, io::kJoints> joint_age_ = [] {
    std::array<int, io::kJoints> a{};
    a.fill(1 << 20);  // never read
    return a;
  }();
  bool imu_seen_ = false;
  protocols::BodyVector last_rate_, last_force_;
};

}  // namespace darwin::controller::app
