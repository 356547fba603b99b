#include "darwin/controller/footstep_planner.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::controller {
namespace {

constexpr double kTol = 1e-12;

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }
bool finite_pos(double v) { return std::isfinite(v) && v > 0.0; }

Pose2D midpoint_frame(const Pose2D& left, const Pose2D& right) {
  return {(left.x + right.x) / 2, (left.y + right.y) / 2,
          wrap_angle(left.yaw + wrap_angle(right.yaw - left.yaw) / 2)};
}

}  // namespace

const char* to_string(GaitPhase p) {
  switch (p) {
    case GaitPhase::Standing: return "standing";
    case GaitPhase::DoubleSupport: return "double_support";
    case GaitPhase::SingleSupport: return "single_support";
  }
  return "?";
}

std::string validate(const FootstepPlannerParams& p) {
  if (!finite_pos(p.timing.single_support)) return "planner: single_support time must be > 0";
  if (!finite_nonneg(p.timing.double_support)) return "planner: double_support time must be >= 0";
  if (!finite_pos(p.half_separation)) return "planner: half_separation d must be > 0";
  if (!finite_pos(p.initial_shift_duration)) return "planner: initial_shift_duration must be > 0";
  if (!finite_pos(p.final_shift_duration)) return "planner: final_shift_duration must be > 0";
  const auto& l = p.limits;
  if (!finite_nonneg(l.max_forward) || !finite_nonneg(l.max_backward) ||
      !finite_nonneg(l.max_lateral) || !finite_nonneg(l.max_turn))
    return "planner: step limits must be finite and >= 0";
  if (l.max_turn >= std::numbers::pi / 2) return "planner: max_turn must be below pi/2 per step";
  if (!finite_pos(p.plan_ahead)) return "planner: plan_ahead must be > 0";
  if (!finite_nonneg(p.retain)) return "planner: retain must be >= 0";
  if (!finite_nonneg(p.commit_ahead)) return "planner: commit_ahead must be >= 0";
  return {};
}

WalkCommand walk_command_from(const StepVector& c, double yaw_per_step) {
  const double T = c.single_support + c.double_support;
  WalkCommand w;
  w.walk = true;
  if (T > 0) {
    w.vx = c.length * std::cos(c.direction) / T;
    w.vy = c.length * std::sin(c.direction) / T;
    w.yaw_rate = yaw_per_step / T;
  }
  return w;
}

Result<FootstepPlanner> FootstepPlanner::create(const FootstepPlannerParams& params) {
  if (auto err = validate(params); !err.empty()) return Error{err};
  FootstepPlanner p;
  p.params_ = params;
  p.steps_.reserve(64);
  p.reset();
  return p;
}

void FootstepPlanner::reset(const Pose2D& w) {
  steps_.clear();
  rest_left_ = w.compose({0, params_.half_separation, 0});
  rest_right_ = w.compose({0, -params_.half_separation, 0});
  command_ = {};
  status_ = {};
}

CommandStatus FootstepPlanner::evaluate(const WalkCommand& c) const {
  CommandStatus s;
  if (!std::isfinite(c.vx) || !std::isfinite(c.vy) || !std::isfinite(c.yaw_rate)) {
    s.invalid = true;
    return s;
  }
  const double T = params_.timing.period();
  const auto& l = params_.limits;
  s.forward_clamped = c.vx * T > l.max_forward + kTol || c.vx * T < -l.max_backward - kTol;
  s.lateral_clamped = 2 * std::abs(c.vy) * T > l.max_lateral + kTol;
  s.turn_clamped = 2 * std::abs(c.yaw_rate) * T > l.max_turn + kTol;
  return s;
}

Footstep FootstepPlanner::next_step(const Footstep* prev, double t_begin, bool closing,
                                    const Foot* forced_swing, double shift_duration, bool in_place) const {
  const auto& P = params_;
  Footstep s;
  Pose2D w;
  if (prev) {
    s.index = prev->index + 1;
    s.swing = other(prev->swing);
    s.stance = prev->to;
    s.from = prev->stance;
    w = prev->walk_frame;
    s.t_begin = s.t_liftoff = prev->t_end;
  } else {
    // First step of a walk, from the feet at the end of what is planned so far.
    Pose2D left = rest_left_, right = rest_right_;
    for (const auto& st : steps_) {
      (st.swing == Foot::Left ? left : right) = st.to;
      (st.swing == Foot::Left ? right : left) = st.stance;
    }
    const auto& c = command_;
    Foot swing = Foot::Right;  // paper: the right foot swings first unless moving left
    if (c.vy > 0 || (c.vy == 0 && c.yaw_rate > 0)) swing = Foot::Left;
    if (forced_swing) swing = *forced_swing;
    // Numbered on from steps still kept from an earlier walk, so an index names one step.
    s.index = steps_.empty() ? 1 : steps_.back().index + 1;
    s.first = true;
    s.swing = swing;
    s.from = swing == Foot::Left ? left : right;
    s.stance = swing == Foot::Left ? right : left;
    w = midpoint_frame(left, right);
    s.t_begin = t_begin;
    s.t_liftoff = t_begin + shift_duration;
  }
  s.closing = closing;
  Pose2D inc;
  if (!closing && !in_place) {
    const double T = P.timing.period();
    const auto& l = P.limits;
    const auto& c = command_;
    const double side = side_sign(s.swing);
    inc.x = std::clamp(c.vx * T, -l.max_backward, l.max_forward);
    if (c.vy * side > 0) inc.y = std::clamp(2 * c.vy * T, -l.max_lateral, l.max_lateral);
    if (c.yaw_rate * side > 0) inc.yaw = std::clamp(2 * c.yaw_rate * T, -l.max_turn, l.max_turn);
    s.status = status_;
  }
  s.walk_frame = w.compose(inc);
  s.to = s.walk_frame.compose({0, side_sign(s.swing) * P.half_separation, 0});
  s.t_touchdown = s.t_liftoff + P.timing.single_support;
  s.t_end = s.t_touchdown + (closing ? P.final_shift_duration : P.timing.double_support);
  s.c = {P.timing.single_support, P.timing.double_support, std::hypot(inc.x, inc.y),
         (inc.x == 0 && inc.y == 0) ? 0.0 : std::atan2(inc.y, inc.x)};
  return s;
}

void FootstepPlanner::replan(double now) {
  const double commit = now + params_.commit_ahead;
  const auto it = std::find_if(steps_.begin(), steps_.end(),
                               [commit](const Footstep& s) { return s.t_liftoff > commit; });
  if (it == steps_.end()) return;
  const Footstep removed = *it;
  steps_.erase(it, steps_.end());
  if (!removed.first) return;  // extension continues from the last committed step
  // The first step of a walk was not lifted yet. If its initial shift has begun the ZMP is
  // already moving towards its stance foot, so the replacement keeps that foot and the timing.
  const bool begun = now >= removed.t_begin;
  if (!command_.walk && !begun) return;  // cancelled before anything moved
  steps_.push_back(next_step(nullptr, removed.t_begin, !command_.walk, begun ? &removed.swing : nullptr,
                             removed.t_liftoff - removed.t_begin));
}

CommandStatus FootstepPlanner::update(double now, const WalkCommand& cmd_in) {
  CommandStatus st = evaluate(cmd_in);
  const WalkCommand cmd = st.invalid ? command_ : cmd_in;
  if (st.invalid) {
    const CommandStatus old = evaluate(command_);
    st.forward_clamped = old.forward_clamped;
    st.lateral_clamped = old.lateral_clamped;
    st.turn_clamped = old.turn_clamped;
  }
  // Drop finished steps, folding them into the rest poses.
  std::size_t drop = 0;
  while (drop < steps_.size() && steps_[drop].t_end < now - params_.retain) {
    const auto& s = steps_[drop];
    (s.swing == Foot::Left ? rest_left_ : rest_right_) = s.to;
    (s.swing == Foot::Left ? rest_right_ : rest_left_) = s.stance;
    ++drop;
  }
  if (drop > 0) steps_.erase(steps_.begin(), steps_.begin() + static_cast<std::ptrdiff_t>(drop));

  if (!(cmd == command_)) {
    command_ = cmd;
    status_ = evaluate(cmd);
    replan(now);
  }

  extend(now);
  return st;
}

void FootstepPlanner::extend(double now) {
  if (!command_.walk) {
    if (!steps_.empty() && !steps_.back().closing)
      steps_.push_back(next_step(&steps_.back(), 0, true, nullptr, 0));
  } else {
    if (steps_.empty() || steps_.back().closing) {
      const double t_begin = steps_.empty() ? now : std::max(now, steps_.back().t_end);
      steps_.push_back(next_step(nullptr, t_begin, false, nullptr, params_.initial_shift_duration));
    }
    while (steps_.back().t_end < now + params_.plan_ahead)
      steps_.push_back(next_step(&steps_.back(), 0, false, nullptr, 0));
  }
}

std::vector<Footstep>::iterator FootstepPlanner::step_with(int index) {
  return std::find_if(steps_.begin(), steps_.end(), [index](const Footstep& s) { return s.index == index; });
}

bool FootstepPlanner::retarget(double now, int index, const Eigen::Vector2d& to) {
  const auto it = step_with(index);
  if (it == steps_.end() || now >= it->t_touchdown) return false;
  if (it->to.x == to.x() && it->to.y == to.y()) return true;
  it->to.x = to.x(), it->to.y = to.y();
  // The walk frame after the step is where the landed foot says it is (the foot sits at W + (0, +-d)).
  it->walk_frame = it->to.compose({0, -side_sign(it->swing) * params_.half_separation, 0});
  steps_.erase(it + 1, steps_.end());
  extend(now);
  return true;
}

bool FootstepPlanner::hasten(double now, int index, double t_touchdown) {
  const auto it = step_with(index);
  if (it == steps_.end() || now < it->t_liftoff || now >= it->t_touchdown) return false;
  if (!std::isfinite(t_touchdown) || t_touchdown <= now || t_touchdown >= it->t_touchdown) return false;
  const double shift = t_touchdown - it->t_touchdown;  // < 0
  it->t_touchdown = t_touchdown;
  it->t_end += shift;
  it->c.single_support = it->t_touchdown - it->t_liftoff;
  // The rest of the walk goes on from the earlier landing, with the command's timing.
  steps_.erase(it + 1, steps_.end());
  extend(now);
  return true;
}

bool FootstepPlanner::step_out(double now, Foot swing, double shift_duration) {
  if (command_.walk || !(shift_duration > 0) || !std::isfinite(shift_duration)) return false;
  if (sample(now).phase != GaitPhase::Standing) return false;
  // In place (the command, not walking, may still hold velocities): where it lands is retarget()'s.
  steps_.push_back(next_step(nullptr, now, false, &swing, shift_duration, true));
  extend(now);  // not walking: the closing step
  return true;
}

GaitSample FootstepPlanner::sample(double t, std::size_t* hint) const {
  GaitSample g;
  if (steps_.empty()) {
    g.left = rest_left_;
    g.right = rest_right_;
    return g;
  }
  auto start_of = [](const Footstep& s) { return s.t_begin; };
  std::size_t j = 0;
  if (hint && *hint < steps_.size() && t >= start_of(steps_[*hint])) j = *hint;
  for (; j < steps_.size(); ++j) {
    const Footstep& s = steps_[j];
    const Support stance = support_of(other(s.swing));
    auto place = [&g, &s](const Pose2D& swing_pose) {
      (s.swing == Foot::Left ? g.left : g.right) = swing_pose;
      (s.swing == Foot::Left ? g.right : g.left) = s.stance;
    };
    if (t < start_of(s)) {  // before this walk began: standing
      place(s.from);
      break;
    }
    if (hint) *hint = j;
    if (t < s.t_liftoff) {
      place(s.from);
      g.phase = GaitPhase::DoubleSupport;
      g.from = Support::Both;
      g.to = stance;
      g.step = &s;
      g.elapsed = t - start_of(s);
      g.duration = s.t_liftoff - s.t_begin;
      return g;
    }
    if (t < s.t_touchdown) {
      place(s.from);
      g.phase = GaitPhase::SingleSupport;
      g.from = g.to = stance;
      g.step = &s;
      g.elapsed = t - s.t_liftoff;
      g.duration = s.t_touchdown - s.t_liftoff;
      return g;
    }
    if (t < s.t_end) {
      place(s.to);
      g.phase = GaitPhase::DoubleSupport;
      g.from = stance;
      g.to = s.closing ? Support::Both : support_of(s.swing);
      g.step = &s;
      g.elapsed = t - s.t_touchdown;
      g.duration = s.t_end - s.t_touchdown;
      return g;
    }
    place(s.to);
    if (j + 1 == steps_.size() && !s.closing) {
      // Walking but the plan ends before t: hold the last stance and say so.
      g.phase = GaitPhase::DoubleSupport;
      g.from = g.to = support_of(s.swing);
      g.beyond_plan = true;
      return g;
    }
  }
  return g;  // standing
}

}  // namespace darwin::controller
