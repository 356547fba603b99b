#pragma once
// Small shared value types. World frame: x forward, y left, z up (right-handed), metres, radians.
#include <cmath>
#include <numbers>

namespace darwin::controller {

enum class Foot { Left, Right };

constexpr Foot other(Foot f) { return f == Foot::Left ? Foot::Right : Foot::Left; }
// +1 for the left foot, -1 for the right one: lateral direction of the foot from the body centre
// (this is the paper's epsilon of eq. 6).
constexpr double side_sign(Foot f) { return f == Foot::Left ? 1.0 : -1.0; }
constexpr const char* to_string(Foot f) { return f == Foot::Left ? "left" : "right"; }

// Angle wrapped to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

// Planar pose on the ground (x, y, heading).
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  // this * rel: rel expressed in this pose's frame.
  Pose2D compose(const Pose2D& rel) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * rel.x - s * rel.y, y + s * rel.x + c * rel.y, wrap_angle(yaw + rel.yaw)};
  }
  // this^-1 * other: other expressed in this pose's frame.
  Pose2D relative(const Pose2D& other) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double dx = other.x - x, dy = other.y - y;
    return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(other.yaw - yaw)};
  }
};

}  // namespace darwin::controller
