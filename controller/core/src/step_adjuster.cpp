#include "darwin/controller/step_adjuster.hpp"

#include <algorithm>
#include <cmath>

namespace darwin::controller {

std::string validate(const StepAdjusterParams& p) {
  if (!(p.period > 0)) return "step_adjust: period must be positive";
  if (!(p.trigger > 0)) return "step_adjust.trigger must be positive (m)";
  if (!(p.gain >= 0)) return "step_adjust.gain must be >= 0";
  if (!(p.high_pass_time > 0)) return "step_adjust.high_pass_time must be positive (s)";
  if (!(p.max_forward >= 0 && p.max_backward >= 0 && p.max_outward >= 0 && p.max_inward >= 0))
    return "step_adjust.max_* must be >= 0 (m)";
  if (p.max_forward > 0.08 || p.max_backward > 0.08 || p.max_outward > 0.08 || p.max_inward > 0.02)
    return "step_adjust.max_*: beyond the DARwIn-OP leg's reach (forward/backward/outward <= 0.08 m, inward <= 0.02 m)";
  if (!(p.max_rate > 0)) return "step_adjust.max_rate must be positive (m/s)";
  if (!(p.min_time_to_touchdown >= 0)) return "step_adjust.min_time_to_touchdown must be >= 0 (s)";
  if (!(p.warmup >= 0)) return "step_adjust.warmup must be >= 0 (s)";
  if (!(p.step_out_shift > 0 && p.step_out_shift <= 1.0)) return "step_adjust.step_out_shift must be in (0, 1] s";
  if (!(p.step_out_rearm >= 0 && p.step_out_rearm <= 10.0)) return "step_adjust.step_out_rearm must be in [0, 10] s";
  if (!(p.recovery_hold >= 0 && p.recovery_hold <= 10.0)) return "step_adjust.recovery_hold must be in [0, 10] s";
  if (!(p.supervisor_share >= 0 && p.supervisor_share <= 1.0)) return "step_adjust.supervisor_share must be in [0, 1]";
  if (!(p.max_hasten >= 0 && p.max_hasten <= 0.3)) return "step_adjust.max_hasten must be in [0, 0.3] s";
  if (!(p.hasten_rate > 0 && p.hasten_rate <= 5)) return "step_adjust.hasten_rate must be in (0, 5] s/s";
  if (!(p.hasten_trigger >= 0 && p.hasten_trigger <= 0.1)) return "step_adjust.hasten_trigger must be in [0, 0.1] m";
  if (!(p.min_single_support > 0 && p.min_single_support <= 2)) return "step_adjust.min_single_support must be in (0, 2] s";
  if (!(p.standing_max_forward >= 0 && p.standing_max_backward >= 0) || p.standing_max_forward > 0.08 ||
      p.standing_max_backward > 0.08)
    return "step_adjust.standing_max_*: must be within [0, 0.08] m (the DARwIn-OP leg's reach)";
  return {};
}

Result<StepAdjuster> StepAdjuster::create(const StepAdjusterParams& params) {
  if (auto e = validate(params); !e.empty()) return Error{e};
  return StepAdjuster(params);
}

void StepAdjuster::reset() {
  state_ = {};
  slow_.setZero();
  started_ = active_ = false;
  nominal_.setZero();
  peak_.setZero();
  started_at_ = 0;
  step_out_.reset();
  hasten_.reset();
  nominal_touchdown_ = 0;
  stepping_out_ = false;
  recovery_ended_ = -1e9;
  rearm_pending_ = false;
  last_active_ = -1e9;
}

bool StepAdjuster::recovering(double now) const {
  return state_.target_index != 0 || stepping_out_ || now - last_active_ <= params_.recovery_hold;
}

std::optional<StepOut> StepAdjuster::take_step_out() {
  auto r = step_out_;
  step_out_.reset();
  return r;
}

std::optional<StepHasten> StepAdjuster::take_hasten() {
  auto r = hasten_;
  hasten_.reset();
  return r;
}

void StepAdjuster::refused() { state_.offset = applied_; }

Eigen::Vector2d StepAdjuster::limit(const Eigen::Vector2d& offset, Foot swing, double yaw, bool standing) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  double fwd = c * offset.x() + s * offset.y(), left = -s * offset.x() + c * offset.y();
  fwd = standing ? std::clamp(fwd, -params_.standing_max_backward, params_.standing_max_forward)
                 : std::clamp(fwd, -params_.max_backward, params_.max_forward);
  // Outward is +left for the left foot, -left for the right one.
  const double out = swing == Foot::Left ? left : -left;
  const double out_limited = std::clamp(out, -params_.max_inward, params_.max_outward);
  left = swing == Foot::Left ? out_limited : -out_limited;
  return {c * fwd - s * left, s * fwd + c * left};
}

std::optional<StepRetarget> StepAdjuster::update(double now, const Eigen::Vector2d& capture_error,
                                                 const std::vector<Footstep>& steps) {
  hasten_.reset();
  const double a = std::min(1.0, params_.period / params_.high_pass_time);
  if (!started_) slow_ = capture_error, started_ = true, started_at_ = now;
  slow_ += a * (capture_error - slow_);
  state_.error = capture_error - slow_;
  const bool armed = now - started_at_ >= params_.warmup;
  if (armed && state_.error.norm() > params_.trigger) active_ = true;

  // The step whose landing can still move: the first not landed with time left.
  const Footstep* target = nullptr;
  for (const auto& s : steps)
    if (s.t_touchdown - now > params_.min_time_to_touchdown) {
      target = &s;
      break;
    }
  // The step being moved has landed (or the plan moved on): done with it.
  if (state_.target_index != 0 && (!target || target->index != state_.target_index)) {
    state_.target_index = 0;
    state_.offset.setZero();
    state_.hasten = 0;
    stepping_out_ = false;
    active_ = armed && state_.error.norm() > params_.trigger;
  }
  if (!target) active_ = armed && state_.error.norm() > params_.trigger;  // nothing to move: no latch
  if (armed && state_.error.norm() > params_.trigger) last_active_ = now;
  if (!active_) return std::nullopt;
  if (!target) {
    // Standing (every planned step is over): step out towards the capture point.
    const bool standing = std::none_of(steps.begin(), steps.end(), [now](const Footstep& s) { return s.t_end > now; });
    // Our last step out's steps are over: the rearm time counts from their end (not a walk's stop).
    if (rearm_pending_ && !steps.empty()) recovery_ended_ = steps.back().t_end, rearm_pending_ = false;
    const double yaw = steps.empty() ? 0.0 : steps.back().walk_frame.yaw;
    const double fore_aft = std::cos(yaw) * state_.error.x() + std::sin(yaw) * state_.error.y();
    const double lateral = -std::sin(yaw) * state_.error.x() + std::cos(yaw) * state_.error.y();
    const bool direction_ok = params_.step_out_sideways || std::abs(fore_aft) >= std::abs(lateral);
    if (standing && params_.step_out && !step_out_ && direction_ok && now - recovery_ended_ >= params_.step_out_rearm) {
      step_out_ = StepOut{lateral >= 0 ? Foot::Left : Foot::Right, params_.step_out_shift};
      stepping_out_ = rearm_pending_ = true;
      ++state_.step_outs;
    }
    return std::nullopt;
  }

  if (state_.target_index == 0) {
    state_.target_index = target->index;
    stepping_out_ = stepping_out_ && target->first;
    nominal_ = {target->to.x, target->to.y};
    nominal_touchdown_ = target->t_touchdown;
    state_.hasten = 0;
    state_.offset.setZero();
    applied_.setZero();
    peak_.setZero();
    ++state_.adjusted_steps;
  }
  // The peak in the direction the push first showed: a swing back does not reverse the landing.
  if (state_.error.norm() > peak_.norm() && (peak_.squaredNorm() == 0 || state_.error.dot(peak_) > 0)) peak_ = state_.error;
  // Towards gain * the peak error, at most max_rate * period per tick.
  const Eigen::Vector2d asked = params_.gain * peak_;
  const Eigen::Vector2d want = limit(asked, target->swing, target->stance.yaw, stepping_out_);
  // The push asks for more than this foot can give: land it sooner, so the other foot steps next.
  if (params_.max_hasten > 0 && now >= target->t_liftoff && !stepping_out_ &&
      (asked - want).norm() > params_.hasten_trigger) {
    const double earliest = std::max({nominal_touchdown_ - params_.max_hasten,
                                      target->t_liftoff + params_.min_single_support,
                                      now + params_.min_time_to_touchdown + params_.period});
    const double t_touchdown = std::max(earliest, target->t_touchdown - params_.hasten_rate * params_.period);
    if (t_touchdown < target->t_touchdown) {
      if (state_.hasten == 0) ++state_.hastened_steps;
      hasten_ = StepHasten{target->index, t_touchdown};
      state_.hasten = nominal_touchdown_ - t_touchdown;
    }
  }
  Eigen::Vector2d step = want - state_.offset;
  const double max_step = params_.max_rate * params_.period;
  if (step.norm() > max_step) step *= max_step / step.norm();
  if (step.squaredNorm() == 0) return std::nullopt;
  applied_ = state_.offset;
  state_.offset += step;
  return StepRetarget{target->index, nominal_ + state_.offset};
}

}  // namespace darwin::controller
