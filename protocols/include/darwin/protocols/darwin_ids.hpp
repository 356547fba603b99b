#pragma once
// The DARwIn-OP bus map (dynamixel-cm730-mx28.md §5.1): servo IDs 1..20 with the framework's joint
// names, plus the other devices on the bus.
#include <array>
#include <cstdint>
#include <string_view>

namespace darwin::protocols {

enum class JointId : std::uint8_t {
  RShoulderPitch = 1, LShoulderPitch, RShoulderRoll, LShoulderRoll, RElbow, LElbow,
  RHipYaw, LHipYaw, RHipRoll, LHipRoll, RHipPitch, LHipPitch, RKnee, LKnee,
  RAnklePitch, LAnklePitch, RAnkleRoll, LAnkleRoll, HeadPan, HeadTilt,
};

inline constexpr int kJointCount = 20;
inline constexpr std::uint8_t kFirstServoId = 1;
inline constexpr std::uint8_t kLastServoId = 20;

inline constexpr std::array<std::string_view, kJointCount> kJointNames{
    "R_SHOULDER_PITCH", "L_SHOULDER_PITCH", "R_SHOULDER_ROLL", "L_SHOULDER_ROLL", "R_ELBOW",
    "L_ELBOW", "R_HIP_YAW", "L_HIP_YAW", "R_HIP_ROLL", "L_HIP_ROLL", "R_HIP_PITCH", "L_HIP_PITCH",
    "R_KNEE", "L_KNEE", "R_ANKLE_PITCH", "L_ANKLE_PITCH", "R_ANKLE_ROLL", "L_ANKLE_ROLL",
    "HEAD_PAN", "HEAD_TILT"};

constexpr std::uint8_t servo_id(JointId j) { return static_cast<std::uint8_t>(j); }
constexpr int joint_index(JointId j) { return static_cast<int>(j) - 1; }
constexpr std::string_view joint_name(std::uint8_t id) {
  return id >= kFirstServoId && id <= kLastServoId ? kJointNames[id - 1] : std::string_view{"?"};
}

// "walkready" (motion page 9), the framework's ready-to-walk pose, in servo counts by ID (§5.3).
inline constexpr std::array<std::uint16_t, kJointCount> kWalkReadyCounts{
    1498, 2518, 1845, 2248, 2381, 1712, 2048, 2048, 2052, 2044,
    1637, 2459, 2653, 1443, 2389, 1707, 2057, 2039, 2048, 2161};

}  // namespace darwin::protocols
