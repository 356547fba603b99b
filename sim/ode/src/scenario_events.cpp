#include "scenario_events.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace darwin::sim::ode {
namespace {

// Half-open [start, start + duration), with a little slack for a start time that is a multiple of
// the step (t = steps * h is not exact in binary).
bool acts_at(double t, double start_s, double duration_s) { return t + 1e-12 >= start_s && t + 1e-12 < start_s + duration_s; }

}  // namespace

ScenarioInputs::ScenarioInputs(std::vector<Push> pushes, std::vector<ButtonPress> buttons)
    : pushes_(std::move(pushes)), push_active_(pushes_.size(), false), presses_(std::move(buttons)) {}

void ScenarioInputs::add_push(const Push& push) {
  pushes_.push_back(push);
  push_active_.push_back(false);
}

void ScenarioInputs::update(double t, std::vector<PlantEvent>& events) {
  active_.clear();
  total_push_.setZero();
  for (size_t i = 0; i < pushes_.size(); ++i) {
    const auto& p = pushes_[i];
    const bool active = acts_at(t, p.start_s, p.duration_s);
    if (active != push_active_[i]) {
      std::ostringstream d;
      d << "push " << i << " F=(" << p.force_world_n.x() << " " << p.force_world_n.y() << " " << p.force_world_n.z() << ") N";
      events.push_back({t, active ? "push_start" : "push_end", d.str()});
      push_active_[i] = active;
    }
    if (!active) continue;
    active_.push_back(p);
    total_push_ += p.force_world_n;
  }
  std::uint8_t bits = 0;
  for (const auto& b : presses_)
    if (acts_at(t, b.start_s, b.duration_s)) bits |= b.bits;
  if (bits != buttons_) {
    for (int bit = 0; bit < 2; ++bit) {
      const std::uint8_t m = static_cast<std::uint8_t>(1u << bit);
      if ((bits & m) != (buttons_ & m))
        events.push_back({t, (bits & m) ? "button_down" : "button_up", bit == 0 ? "mode" : "start"});
    }
    buttons_ = bits;
  }
}

void FallDetector::update(double t, const Eigen::Isometry3d& trunk, const Eigen::Vector3d& ground_normal,
                          std::vector<PlantEvent>& events) {
  if (fallen_) return;
  const double tilt = std::acos(std::clamp(trunk.linear().col(2).dot(ground_normal), -1.0, 1.0));
  const double height = ground_normal.dot(trunk.translation());
  if (tilt > p_.max_tilt_rad || height < p_.min_trunk_height_m) {
    fallen_ = true;
    fall_time_ = t;
    std::ostringstream d;
    d << "tilt " << tilt << " rad, trunk height " << height << " m";
    events.push_back({t, "fall", d.str()});
  }
}

void FallDetector::reset() {
  fallen_ = false;
  fall_time_.reset();
}

}  // namespace darwin::sim::ode
