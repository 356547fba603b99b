#pragma once
// The swing foot from the measured legs: where it lands and how level.
//
// The plan places the swing sole in a torso frame that is assumed to stand on the stance leg exactly
// as planned. On the robot it does not: the stance leg gives under the load, the trunk leans back and
// rolls towards the swing side, and the swing hip and knee lag their goals under the leg's inertia
// during the fast knee extension before touch-down. Each of these tilts the swing sole toe-up or drops
// it, so it lands on its heel or edge tens of milliseconds before the plan's single support ends (on the
// ODE robot 50-60 ms early, the sole pitched -3.6 deg). Two corrections from the encoders alone (present
// positions, no IMU):
//  * placement: the swing sole target is its planned pose relative to the planned stance sole, put on
//    the stance sole where the stance leg's encoders place it:
//      T = FK(stance, measured) FK(stance, planned)^-1 FK(swing, planned)   (torso frame),
//    then the leg IK. The stance sole is flat on the ground, so this is the plan in the world;
//  * leveling: the swing ankle pitch and roll are solved so that the sole normal is the target's given
//    the swing shank (hip and knee) as measured, not as commanded.
// Per leg weight w (the share of both corrections applied): 1 for the swing leg in single support,
// 0 for the stance leg; in the double support after a step, 1 - the leg's load share for both feet (the
// landed foot stays level while it takes the load, the other one is already placed relative to it when
// it lifts); in the start and stop shifts and standing, max(0, 1 - 2 share), 0 with the ZMP midway.
// Loads as in compliance.hpp (left_load_share).
#include <string>

#include "darwin/controller/leg_kinematics.hpp"
#include "darwin/controller/walking_pattern_generator.hpp"

namespace darwin::controller {

struct SwingFeedbackParams {
  double placement = 0.0;  // 0 disables, 1 = the full correction
  double leveling = 0.0;   // 0 disables, 1 = the full correction
  // Tilt (used only when update() is given the trunk's tilt, i.e. during recovery steps): a push tips
  // the whole robot about the stance sole's edge (forward pushes: 20-25 deg about the toe), and a
  // swing foot placed in the torso frame then lands in the air or not at all. With tilt, placement
  // also turns the plan's swing pose about that edge by the measured tilt, so the foot goes where the
  // plan puts it in the world. 0 disables, 1 = the full correction.
  double tilt = 0.0;
  // The sole's edges from the sole frame's origin (under the ankle), m: the pivots of the tilt.
  // docs/darwin-op-model.md 6.1: a 0.105 x 0.066 m sole centred 6 mm behind and 11 mm outside the ankle.
  double sole_front = 0.0465, sole_back = 0.0585, sole_outer = 0.044, sole_inner = 0.022;
};

// The trunk's tilt relative to the plan's (measured minus planned, rad; pitch > 0 nose down,
// roll > 0 right side down).
struct TrunkTilt {
  double roll = 0, pitch = 0;
};
std::string validate(const SwingFeedbackParams& p);  // empty when valid

struct LegTargets {
  LegAngles left{}, right{};  // IK convention (rad)
};

class SwingFootFeedback {
 public:
  explicit SwingFootFeedback(const SwingFeedbackParams& params = {}, const LegGeometry& geometry = {},
                             LimitSource limits = LimitSource::Intersection);
  void reset() { stepped_ = false, weight_left_ = weight_right_ = 0; }
  // Leg angles to command instead of out.left_leg / out.right_leg, given both legs' angles as the
  // encoders read them (IK convention; the answer to the previous goals). Pass the planned angles when
  // no reading is available: the corrections are then zero. No allocation.
  // With `tilt` (and params.tilt > 0) the placement also undoes the robot's tilt about the stance sole.
  LegTargets update(const TickOutput& out, const LegAngles& measured_left, const LegAngles& measured_right,
                    const TrunkTilt* tilt = nullptr);
  // The weight w each leg got in the last update.
  double weight(Foot f) const { return f == Foot::Left ? weight_left_ : weight_right_; }

 private:
  LegAngles corrected(Foot side, double w, const LegAngles& plan, const LegAngles& plan_other,
                      const LegAngles& measured, const LegAngles& measured_other, const TrunkTilt* tilt) const;
  // The stance sole's rotation about its edge (in its own frame) for the trunk's tilt.
  Eigen::Isometry3d sole_tilt(Foot stance, const Eigen::Isometry3d& stance_planned, const TrunkTilt& tilt) const;

  SwingFeedbackParams params_;
  LegGeometry geometry_;
  LegJointLimits limits_;
  bool stepped_ = false;  // a single support since the last standing phase
  double weight_left_ = 0, weight_right_ = 0;
};

}  // namespace darwin::controller
