#include "walk_schedule.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace darwin::controller::app {

std::optional<WalkSegment> parse_walk_segment(const std::string& text, double default_duration, std::string& error) {
  WalkSegment seg;
  std::string values = text;
  seg.duration = default_duration;
  if (const auto at = text.find('@'); at != std::string::npos) {
    values = text.substr(0, at);
    try {
      std::size_t used = 0;
      seg.duration = std::stod(text.substr(at + 1), &used);
      if (used != text.size() - at - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      error = "--walk '" + text + "': the duration after @ must be a number of seconds";
      return std::nullopt;
    }
  }
  double v[3];
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = values.find(',', pos);
    const std::string field = values.substr(pos, i < 2 ? comma - pos : std::string::npos);
    try {
      std::size_t used = 0;
      v[i] = std::stod(field, &used);
      if (used != field.size() || !std::isfinite(v[i])) throw std::invalid_argument("bad");
    } catch (const std::exception&) {
      error = "--walk '" + text + "': expected VX,VY,WZ (m/s, m/s, rad/s), e.g. 0.1,0,0@10";
      return std::nullopt;
    }
    if (i < 2 && comma == std::string::npos) {
      error = "--walk '" + text + "': expected three comma-separated values VX,VY,WZ";
      return std::nullopt;
    }
    pos = comma + 1;
  }
  if (!(seg.duration > 0)) {
    error = "--walk '" + text + "': duration must be positive";
    return std::nullopt;
  }
  seg.command = {v[0], v[1], v[2], v[0] != 0 || v[1] != 0 || v[2] != 0};
  return seg;
}

std::string check_reachable(const WalkCommand& c, const PatternGeneratorParams& g) {
  const auto& lim = g.planner.limits;
  const double t = g.planner.timing.period();
  char buf[256];
  if (c.vx * t > lim.max_forward + 1e-12 || -c.vx * t > lim.max_backward + 1e-12) {
    std::snprintf(buf, sizeof buf, "walk command vx = %.3f m/s needs %.3f m steps; the configured limit is %.3f m (step.max_%s)",
                  c.vx, std::abs(c.vx) * t, c.vx > 0 ? lim.max_forward : lim.max_backward, c.vx > 0 ? "forward" : "backward");
    return buf;
  }
  if (2 * std::abs(c.vy) * t > lim.max_lateral + 1e-12) {
    std::snprintf(buf, sizeof buf, "walk command vy = %.3f m/s needs %.3f m side steps; the configured limit is %.3f m (step.max_lateral)",
                  c.vy, 2 * std::abs(c.vy) * t, lim.max_lateral);
    return buf;
  }
  if (2 * std::abs(c.yaw_rate) * t > lim.max_turn + 1e-12) {
    std::snprintf(buf, sizeof buf, "walk command yaw rate = %.3f rad/s needs %.1f deg turns per step; the configured limit is %.1f deg (step.max_turn_deg)",
                  c.yaw_rate, 2 * std::abs(c.yaw_rate) * t * 180 / std::numbers::pi, lim.max_turn * 180 / std::numbers::pi);
    return buf;
  }
  return {};
}

double schedule_duration(std::span<const WalkSegment> schedule) {
  double total = 0;
  for (const auto& s : schedule) total += s.duration;
  return total;
}

WalkCommand command_at(std::span<const WalkSegment> schedule, double t) {
  double t_seg = 0;
  for (const auto& s : schedule) {
    if (t < t_seg + s.duration) return s.command;
    t_seg += s.duration;
  }
  return {};
}

}  // namespace darwin::controller::app
