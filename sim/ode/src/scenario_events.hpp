#pragma once
// What happens to the robot during a run, without ODE: the scenario's (and ad hoc) pushes and
// button presses as a function of time, and fall detection from the trunk pose. Both append their
// PlantEvents (push_start/end, button_down/up, fall) to the plant's event list.
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <vector>

#include "darwin/sim/ode/ode_plant.hpp"

namespace darwin::sim::ode {

class ScenarioInputs {
 public:
  ScenarioInputs() = default;
  ScenarioInputs(std::vector<Push> pushes, std::vector<ButtonPress> buttons);

  void add_push(const Push& push);

  // The inputs at time t: which pushes act and which button bits are held, each over
  // [start, start + duration). Every change since the previous update() is logged in `events`
  // (pushes first, in push order, then buttons: mode, start).
  void update(double t, std::vector<PlantEvent>& events);

  const std::vector<Push>& active_pushes() const { return active_; }  // as of the last update()
  const Eigen::Vector3d& total_push_force() const { return total_push_; }
  std::uint8_t buttons() const { return buttons_; }

 private:
  std::vector<Push> pushes_;
  std::vector<bool> push_active_;
  std::vector<ButtonPress> presses_;
  std::vector<Push> active_;
  Eigen::Vector3d total_push_ = Eigen::Vector3d::Zero();
  std::uint8_t buttons_ = 0;
};

class FallDetector {
 public:
  explicit FallDetector(const FallParams& params) : p_(params) {}

  // Fallen: the trunk's z axis tilted more than max_tilt_rad from the ground normal, or the trunk
  // origin lower than min_trunk_height_m above the ground plane (through the world origin).
  // Latched: the first detection logs a "fall" event; later calls do nothing until reset().
  void update(double t, const Eigen::Isometry3d& trunk_world, const Eigen::Vector3d& ground_normal,
              std::vector<PlantEvent>& events);
  void reset();

  bool fallen() const { return fallen_; }
  std::optional<double> fall_time_s() const { return fall_time_; }

 private:
  FallParams p_;
  bool fallen_ = false;
  std::optional<double> fall_time_;
};

}  // namespace darwin::sim::ode
