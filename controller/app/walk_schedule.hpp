#pragma once
// The walk schedule: a sequence of walk commands, each held for a duration, as given by --walk
// ("VX,VY,WZ[@SECONDS]"), and the check that refuses commands the step limits cannot reach.
#include <optional>
#include <span>
#include <string>

#include "darwin/controller/walking_pattern_generator.hpp"

namespace darwin::controller::app {

struct WalkSegment {
  WalkCommand command;
  double duration = 0;  // s
};

// "VX,VY,WZ" or "VX,VY,WZ@SECONDS" (m/s, m/s, rad/s); nullopt with `error` set (one line) otherwise.
std::optional<WalkSegment> parse_walk_segment(const std::string& text, double default_duration, std::string& error);

// Empty when the planner can take `command` without clamping it, otherwise one line naming the limit:
// the user asked for something the robot cannot do.
std::string check_reachable(const WalkCommand& command, const PatternGeneratorParams& params);

// Sum of the durations (s).
double schedule_duration(std::span<const WalkSegment> schedule);
// The command of the segment that contains controller time `t` >= 0 (s from the first walking tick);
// standing still (WalkCommand{}) from the end of the schedule on.
WalkCommand command_at(std::span<const WalkSegment> schedule, double t);

}  // namespace darwin::controller::app
