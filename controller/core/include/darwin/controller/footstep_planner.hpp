#pragma once
// Footstep planner (paper 2.1). A walk frame W (the paper's reference point / CoM path frame)
// advances by command * step period on every step; the swing foot lands at W (+) (0, +-d, 0).
// Lateral and turning components are applied, doubled, only on steps whose swing foot is on the
// side of the motion (left foot for +vy / +yaw rate), and the other foot merely realigns: average
// speed is unchanged and the feet never close inside the nominal separation 2d.
//
// Timeline of a walk started at t0 (all times absolute, seconds):
//   [t0, t0 + initial_shift)      double support, ZMP midpoint -> first stance foot (paper S_0)
//   then per step i:  [liftoff, touchdown) single support, [touchdown, end) double support
//   a stop adds a closing step that lands the swing foot beside the stance foot; its double
//   support lasts final_shift and ends standing (ZMP back at the midpoint).
// Steps that have lifted off (or lift off within commit_ahead) are committed; a changed command
// replans only later steps.
#include <cstddef>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "darwin/controller/result.hpp"
#include "darwin/controller/types.hpp"

namespace darwin::controller {

struct StepTiming {
  // 0.35 s per step. A tenth of a second of double support keeps the ideal-model ZMP error of
  // the preview controller near 6 mm with R = 1e-6 (0.06 s gives ~12 mm).
  double single_support = 0.25;  // T_ss
  double double_support = 0.10;  // T_ds between steps
  double period() const { return single_support + double_support; }
};

// Per-step limits on the walk-frame increment (what the swing foot gains relative to the nominal
// side-by-side placement). Lateral and turn apply to the leading (outward-moving) foot.
struct StepLimits {
  double max_forward = 0.08;    // m per step
  double max_backward = 0.05;   // m per step
  double max_lateral = 0.04;    // m per leading step (= 2 |vy| T_step)
  double max_turn = 0.35;       // rad per leading step (= 2 |yaw rate| T_step)
};

struct FootstepPlannerParams {
  StepTiming timing;
  double half_separation = 0.042;        // d: lateral distance of each foot from W (hip 0.037 + 0.005)
  double initial_shift_duration = 0.4;   // S_0 initialisation period (double support)
  double final_shift_duration = 0.4;     // last double support, back to the midpoint
  StepLimits limits;
  double plan_ahead = 2.0;               // steps are kept planned to now + plan_ahead (>= preview)
  // Steps lifting off before now + commit_ahead are committed: a new command takes effect after
  // them. Changing the ZMP reference close ahead makes the preview controller jerk, so a little
  // commitment buys smoother command changes and stops at the price of latency.
  double commit_ahead = 0.35;   // about one step
  double retain = 0.5;                   // finished steps kept this long for queries in the past
};
std::string validate(const FootstepPlannerParams& p);  // empty when valid

struct WalkCommand {
  double vx = 0;         // m/s, in the walk frame
  double vy = 0;         // m/s, + = left
  double yaw_rate = 0;   // rad/s, + = counter-clockwise
  bool walk = false;     // false: finish the committed step, close the feet, stand
  bool operator==(const WalkCommand&) const = default;
};

// The paper's step vector c = [T_ss, T_ds, S, theta]: timing, walk-frame advance per step S and
// its direction theta in the walk frame.
struct StepVector {
  double single_support = 0;
  double double_support = 0;
  double length = 0;
  double direction = 0;
};
// Command that produces the step vector c (with yaw_per_step rad of turning per step).
WalkCommand walk_command_from(const StepVector& c, double yaw_per_step = 0.0);

struct CommandStatus {
  bool forward_clamped = false;
  bool lateral_clamped = false;
  bool turn_clamped = false;
  bool invalid = false;  // non-finite command: ignored, the previous command stays in force
  bool any() const { return forward_clamped || lateral_clamped || turn_clamped || invalid; }
};

enum class Support { Both, Left, Right };
inline Support support_of(Foot f) { return f == Foot::Left ? Support::Left : Support::Right; }

struct Footstep {
  int index = 0;            // 1, 2, ... within one walk
  Foot swing = Foot::Right;
  Pose2D from;              // swing foot at lift-off
  Pose2D to;                // swing foot at touch-down
  Pose2D stance;            // the other foot, fixed during the step
  Pose2D walk_frame;        // W after this step
  double t_begin = 0;       // start of the step: the initial shift's start for a first step, else t_liftoff
  double t_liftoff = 0;
  double t_touchdown = 0;
  double t_end = 0;         // end of the double support that follows touch-down
  bool first = false;       // preceded by the initial shift [t_begin, t_liftoff)
  bool closing = false;     // lands beside the stance foot; the walk ends at t_end
  CommandStatus status;     // clamping applied when this step was planned
  StepVector c;             // the realised paper c of this step
};

enum class GaitPhase { Standing, DoubleSupport, SingleSupport };
const char* to_string(GaitPhase p);

struct GaitSample {
  GaitPhase phase = GaitPhase::Standing;
  Support from = Support::Both;  // ZMP support at the start of the phase
  Support to = Support::Both;    // ... and at its end (equal to `from` in single support)
  Pose2D left, right;            // landed feet; in single support the swing foot is at lift-off
  const Footstep* step = nullptr;  // SS: executing step; DS: step that just landed or, for the
                                   // initial shift, the first step; null when standing
  double elapsed = 0;            // time into the phase
  double duration = 0;           // phase length (0 when standing)
  bool beyond_plan = false;      // t is past the planned steps while walking (plan_ahead too short)
  double fraction() const { return duration > 0 ? elapsed / duration : 0.0; }
};

class FootstepPlanner {
 public:
  static Result<FootstepPlanner> create(const FootstepPlannerParams& params);

  const FootstepPlannerParams& params() const { return params_; }

  // Standing with the feet at walk_frame (+) (0, +-d, 0); forgets all steps.
  void reset(const Pose2D& walk_frame = {});

  // Per tick. Applies a changed command to steps not yet lifted off, starts or stops walks,
  // drops old steps and keeps the plan filled to now + plan_ahead. Reports clamping.
  CommandStatus update(double now, const WalkCommand& command);

  // Gait state at time t (t should be >= now - retain). `hint` speeds up monotone sweeps.
  // GaitSample::step points into steps() and is valid until the next update().
  GaitSample sample(double t, std::size_t* hint = nullptr) const;

  // Moves the landing of step `index` (one not yet landed at `now`, also one in flight) to `to`
  // (position only: its heading stays) and re-plans every later step from there: the walk goes on
  // from where that foot lands. What a recovery step needs; the ZMP reference and the swing foot
  // follow, since both are sampled from the steps. false (nothing changed) when there is no such
  // step or it has landed.
  bool retarget(double now, int index, const Eigen::Vector2d& to);

  // Lands step `index`, in flight at `now`, at `t_touchdown` instead (earlier, after `now`): its single
  // support ends sooner, the double support that follows keeps its length, and every later step is
  // re-planned from its new end. The swing foot, sampled by its phase's elapsed / duration, jumps
  // unless the caller moves the touch-down a little per tick. false (nothing changed) when the step is
  // not in flight or `t_touchdown` is not between `now` and its present touch-down.
  bool hasten(double now, int index, double t_touchdown);

  // Standing push recovery: from standing (no walk commanded, the plan at rest at `now`), one step
  // of `swing` after an initial shift of `shift_duration` (shorter than a walk's, to lift the foot
  // in time), landing where the feet stand (retarget() moves it), then the closing step of the
  // other foot beside it and standing again. false (nothing changed) when not standing.
  bool step_out(double now, Foot swing, double shift_duration);

  const std::vector<Footstep>& steps() const { return steps_; }
  const WalkCommand& command() const { return command_; }
  bool walking() const { return !steps_.empty(); }

 private:
  Footstep next_step(const Footstep* prev, double t_begin, bool closing,
                     const Foot* forced_swing, double shift_duration, bool in_place = false) const;
  CommandStatus evaluate(const WalkCommand& c) const;
  void replan(double now);
  std::vector<Footstep>::iterator step_with(int index);  // steps_.end() when there is none
  // Appends steps after the last one as the command asks (a closing step, or steps to plan_ahead).
  void extend(double now);

  FootstepPlannerParams params_;
  std::vector<Footstep> steps_;
  Pose2D rest_left_, rest_right_;  // feet before steps_.front() (or now, when no steps)
  WalkCommand command_;
  CommandStatus status_;
};

}  // namespace darwin::controller
