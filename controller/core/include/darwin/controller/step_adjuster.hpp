#pragma once
// StepAdjuster: recovery steps. When a push moves the measured capture point away from the plan's
// by more than the ankles and hips absorb, the next landing moves with it: the swing foot in flight
// if it still has time, else the next step. The offset is the capture-point error (high-passed, so
// a steady estimator offset is not a push) times a gain, limited per direction to what the leg
// reaches without the feet colliding, and slewed at a bounded rate so the swing foot re-targets
// smoothly. A landing follows the largest error seen while it is the target, so it moves one way
// only (the error swings back after a push; a foot chasing it would wander). Below the trigger
// nothing is ever moved: the undisturbed plan stays bit for bit.
//
// Why not the textbook LIPM extrapolation (offset = error * e^(omega * time to touch-down)): on the
// position-controlled DARwIn-OP the capture-point error does not diverge like a free pendulum's; it
// peaks about 0.1-0.2 s after the push and then decays by itself (measured: 1.2 N*s sideways at
// mid single support, error peaks at 84 mm and is back under 10 mm 0.5 s later). The extrapolation
// asks for steps ten times longer than the leg has.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "darwin/controller/footstep_planner.hpp"
#include "darwin/controller/result.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

namespace darwin::controller {

struct StepAdjusterParams {
  double period = 0.01;             // s, control period
  double trigger = 0.04;            // m: |capture-point error| (high-passed) that moves a landing
  double gain = 1.0;                // landing offset per metre of capture-point error
  double high_pass_time = 2.0;      // s: slower drifts (estimator offsets) are not pushes
  // Limits of the offset from the planned landing, in the swing foot's heading frame. Inward means
  // towards the stance foot: the feet would collide, so it stays small.
  // Forward/backward are 0 by default: after a sideways push the fore-aft error swings both ways
  // with the trunk's pitch, and landings that followed it made the robot worse (measured).
  double max_forward = 0.0, max_backward = 0.0, max_outward = 0.03, max_inward = 0.005;
  double max_rate = 0.6;            // m/s: how fast a landing may move (the swing foot follows it)
  double min_time_to_touchdown = 0.06;  // s: closer to touch-down the landing is left alone
  double warmup = 1.0;              // s after reset() without triggers (the estimate settles)
  // Standing push recovery: past the trigger while standing, step with the foot on the side the
  // capture point went (the other would cross over), after an initial shift of step_out_shift
  // (a walk's 0.4 s is too slow: the capture point runs away in about 1/omega = 0.14 s), then
  // close the feet. That step may also move fore-aft, within standing_max_forward/backward.
  bool step_out = true;
  double step_out_shift = 0.10;     // s
  double standing_max_forward = 0.05, standing_max_backward = 0.04;  // m
  // Pushed sideways, the robot rolls onto the push-side foot's outer edge: that foot carries all
  // the weight and cannot lift (the other would cross over). Measured: a step out lowered the
  // sideways standing threshold (1.93 against 2.09 N*s), so by default only a push that is mostly
  // fore-aft (|fore-aft| >= |lateral| error) steps out.
  bool step_out_sideways = false;
  // No step out within this long after a recovery ends: the trunk's rebound after a caught push
  // reverses the error, and a second step that chased it fell backwards (measured).
  double step_out_rearm = 1.0;      // s
  // A recovery lasts while a landing moves or a step out is under way, and this long after the
  // error was last past the trigger (recovering(): what turns the swing foot's tilt correction on).
  double recovery_hold = 0.6;       // s
  // The share of the supervisory term u_s (fuzzy+step) kept while recovering(): the walk loop's.
  double supervisor_share = 1.0;
  // Shorter single support: while the foot in flight is the target and the landing the push asks
  // for lies more than hasten_trigger beyond what the limits allow, in any direction (outward past
  // max_outward; fore-aft, whose limits are 0 by default, so a fore-aft error counts too; or
  // towards the stance side, where the feet would collide), its touch-down comes earlier by
  // hasten_rate s per s, by at most max_hasten and never below min_single_support, so that the next
  // step (the other foot, which can step that way) comes sooner. max_hasten 0 disables it.
  double max_hasten = 0.0;          // s
  double hasten_rate = 0.5;         // s of touch-down per s
  double hasten_trigger = 0.01;     // m
  double min_single_support = 0.25; // s
};
std::string validate(const StepAdjusterParams& p);

struct StepAdjusterState {
  Eigen::Vector2d error = Eigen::Vector2d::Zero();     // high-passed capture-point error (walk frame)
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();    // applied to the target step's landing
  int target_index = 0;                                // step being moved (0: none)
  int adjusted_steps = 0;                              // steps moved since reset()
  int step_outs = 0;                                   // standing recoveries begun since reset()
  double hasten = 0;                                   // s the target step's touch-down came earlier
  int hastened_steps = 0;                              // steps landed sooner since reset()
};


class StepAdjuster {
 public:
  static Result<StepAdjuster> create(const StepAdjusterParams& params);

  void reset();
  // One period: the capture-point error (estimate - plan, walk frame) and the plan as it stands
  // (before this period's tick). Returns the retarget for this tick, if a landing moves.
  std::optional<StepRetarget> update(double now, const Eigen::Vector2d& capture_error,
                                     const std::vector<Footstep>& steps);
  // The last retarget was refused (out of the leg's reach): the offset goes back to the last one
  // applied, so the state and the log say where the landing really is.
  void refused();
  // The standing recovery update() asked for, once: the caller passes it to the pattern generator.
  std::optional<StepOut> take_step_out();
  // The earlier touch-down update() asked for this period, once (max_hasten > 0 only).
  std::optional<StepHasten> take_hasten();
  // A recovery is under way at `now` (the time of the last update()).
  bool recovering(double now) const;
  const StepAdjusterState& state() const { return state_; }
  const StepAdjusterParams& params() const { return params_; }

 private:
  explicit StepAdjuster(const StepAdjusterParams& p) : params_(p) {}
  // The limited offset for a step whose swing foot is `swing`, heading `yaw`.
  Eigen::Vector2d limit(const Eigen::Vector2d& offset, Foot swing, double yaw, bool standing) const;
  StepAdjusterParams params_;
  StepAdjusterState state_;
  Eigen::Vector2d slow_ = Eigen::Vector2d::Zero();
  bool started_ = false;
  bool active_ = false;
  Eigen::Vector2d nominal_ = Eigen::Vector2d::Zero();  // the target step's landing as planned
  Eigen::Vector2d peak_ = Eigen::Vector2d::Zero();     // largest error seen while moving this step
  Eigen::Vector2d applied_ = Eigen::Vector2d::Zero();  // the offset before the last retarget
  double started_at_ = 0;
  std::optional<StepOut> step_out_;  // asked for, not yet taken
  std::optional<StepHasten> hasten_;  // asked for this period, not yet taken
  double nominal_touchdown_ = 0;      // the target step's touch-down as planned
  bool stepping_out_ = false;        // the target is a standing recovery's step
  double recovery_ended_ = -1e9;     // when the last standing recovery's steps were over
  bool rearm_pending_ = false;         // a step out was asked for and its end not yet noted
  double last_active_ = -1e9;        // the last update() with the error past the trigger
};

}  // namespace darwin::controller
