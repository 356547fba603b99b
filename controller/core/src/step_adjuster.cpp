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
}

void StepAdjuster::refused() { state_.offset = applied_; }

Eigen::Vector2d StepAdjuster::limit(const Eigen::Vector2d& offset, Foot swing, double yaw) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  double fwd = c * offset.x() + s * offset.y(), left = -s * offset.x() + c * offset.y();
  fwd = std::clamp(fwd, -params_.max_backward, params_.max_forward);
  // Outward is +left for the left foot, -left for the right one.
  const double out = swing == Foot::Left ? left : -left;
  const double out_limited = std::clamp(out, -params_.max_inward, params_.max_outward);
  left = swing == Foot::Left ? out_limited : -out_limited;
  return {c * fwd - s * left, s * fwd + c * left};
}

std::optional<StepRetarget> StepAdjuster::update(double now, const Eigen::Vector2d& capture_error,
                                                 const std::vector<Footstep>& steps) {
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
    active_ = armed && state_.error.norm() > params_.trigger;
  }
  if (!active_ || !target) return std::nullopt;

  if (state_.target_index == 0) {
    state_.target_index = target->index;
    nominal_ = {target->to.x, target->to.y};
    state_.offset.setZero();
    applied_.setZero();
    peak_.setZero();
    ++state_.adjusted_steps;
  }
  // The peak in the direction the push first showed: a swing back does not reverse the landing.
  if (state_.error.norm() > peak_.norm() && (peak_.squaredNorm() == 0 || state_.error.dot(peak_) > 0)) peak_ = state_.error;
  // Towards gain * the peak error, at most max_rate * period per tick.
  const Eigen::Vector2d want = limit(params_.gain * peak_, target->swing, target->stance.yaw);
  Eigen::Vector2d step = want - state_.offset;
  const double max_step = params_.max_rate * params_.period;
  if (step.norm() > max_step) step *= max_step / step.norm();
  if (step.squaredNorm() == 0) return std::nullopt;
  applied_ = state_.offset;
  state_.offset += step;
  return StepRetarget{target->index, nominal_ + state_.offset};
}

}  // namespace darwin::controller
