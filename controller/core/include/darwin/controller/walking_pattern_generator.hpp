#pragma once
// One tick of the walking pattern generator (paper Fig. 1 without the fuzzy supervisor):
// command -> footstep plan -> ZMP reference -> preview control (x and y) -> COM, swing foot,
// torso pose -> leg IK -> 12 joint angles. Plain structs in and out, so a robot I/O layer can call
// tick() every period and a supervisory layer can feed u_s. No allocation or exceptions per tick.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "darwin/controller/body_mass.hpp"
#include "darwin/controller/footstep_planner.hpp"
#include "darwin/controller/leg_kinematics.hpp"
#include "darwin/controller/preview_control.hpp"
#include "darwin/controller/result.hpp"
#include "darwin/controller/swing_trajectory.hpp"
#include "darwin/controller/zmp_reference.hpp"

namespace darwin::controller {

struct PatternGeneratorParams {
  PreviewParams preview;            // z_c, T, horizon, Q, R
  FootstepPlannerParams planner;    // plan_ahead is raised to cover the preview if needed
  ZmpReferenceParams zmp;
  SwingParams swing;
  LegGeometry leg;
  LimitSource limits = LimitSource::Intersection;
  // Whole-body COM in the torso frame. The default is the darwin-op-model.md mass data (Webots
  // torso COM) in the default crouch; with the ROBOTIS CAD torso COM it is about (-0.006, 0, -0.109).
  // The torso height follows as z_c - com_offset.z (upright torso): 0.323 m, hip at 0.2008 m.
  Eigen::Vector3d com_offset{-0.016, 0.0, -0.123};
  // How the torso is placed under the planned COM. Lumped: the COM is com_offset in the torso frame,
  // whatever the legs do. Links: com_offset is only the first guess; the torso is then moved
  // horizontally until the link-by-link mass model's COM (body_mass.hpp: the legs as solved, the
  // arms and head at upper_body) is on the plan. The legs' mass stays with the feet, so with the
  // lumped model the whole-body COM sways ~70 % as far as planned (measured on darwin-sim), and the
  // walk-ready arms put it ~9 mm behind com_offset.
  enum class ComModel { Lumped, Links };
  ComModel com_model = ComModel::Lumped;
  ServoAngles upper_body{};         // Links: servo angles of IDs 1-6, 19, 20 (7-18 come from the IK)
  BodyMassModel body;               // Links: the mass model
  int com_iterations = 2;           // Links: corrections per tick, from the last tick's torso shift
  // Kajita's second preview stage (Kajita et al. 2003, "Biped walking pattern generation by using
  // preview control of zero-moment point"): each tick the cart-table plan is rolled
  // multibody_horizon ahead, the multibody ZMP of that motion (body_mass_points: the feet as planned,
  // the legs by IK, the arms and head at upper_body) is compared with the reference, and a second
  // preview controller with the same gains moves the COM by the correction whose cart-table ZMP is
  // that difference. None: the cart-table plan alone. Multibody needs the lumped COM model.
  enum class ZmpCorrection { None, Multibody };
  ZmpCorrection zmp_correction = ZmpCorrection::None;
  double multibody_horizon = 0.8;   // s; the correction's reference beyond it is zero
  double torso_pitch = 0.0;         // constant forward lean of the torso (rad)
  // Construction-time reach check: the feet at +-(max step / 2 + reach_margin) from the COM,
  // at +-max_turn/2 and at the lift height must all be solvable within the joint limits.
  double reach_margin = 0.02;
};

// An Eigen::Vector2d whose default constructor zeroes, so that both `TickInput{}` and
// `TickInput{cmd, {}}` carry a zero supervisory term (Eigen's own default leaves it uninitialised).
struct ZeroedVector2d : Eigen::Vector2d {
  ZeroedVector2d() : Eigen::Vector2d(0.0, 0.0) {}
  ZeroedVector2d(double x, double y) : Eigen::Vector2d(x, y) {}
  template <typename Derived>
  ZeroedVector2d(const Eigen::MatrixBase<Derived>& v) : Eigen::Vector2d(v) {}  // NOLINT
  template <typename Derived>
  ZeroedVector2d& operator=(const Eigen::MatrixBase<Derived>& v) {
    Eigen::Vector2d::operator=(v);
    return *this;
  }
};

// Move the landing of a step not yet landed (FootstepPlanner::retarget), before the tick samples
// the plan: the ZMP reference, the preview and the swing foot all see the new landing.
struct StepRetarget {
  int index = 0;
  Eigen::Vector2d to = Eigen::Vector2d::Zero();
};

// Begin a recovery from standing (FootstepPlanner::step_out), before the tick samples the plan.
struct StepOut {
  Foot swing = Foot::Right;
  double shift_duration = 0.1;  // s
};

// Land the step in flight sooner (FootstepPlanner::hasten), before the tick samples the plan.
struct StepHasten {
  int index = 0;
  double t_touchdown = 0;  // s, the new touch-down time
};

struct TickInput {
  WalkCommand command;
  ZeroedVector2d u_s;  // supervisory term (x, y), enters eq. 11 as u = ... - u_s (COM jerk, m/s^3)
  std::optional<StepOut> step_out;
  std::optional<StepRetarget> retarget;
  std::optional<StepHasten> hasten;
};

enum class TickStatus { Ok, IkFailed, PlanTooShort };
const char* to_string(TickStatus s);

struct TickOutput {
  TickStatus status = TickStatus::Ok;
  IkStatus ik_left = IkStatus::Ok;
  IkStatus ik_right = IkStatus::Ok;
  CommandStatus command_status;
  bool retarget_refused = false;         // TickInput::retarget was not applied: its landing is out of the leg's reach
  bool stepped_out = false;              // TickInput::step_out began a recovery step (false: not standing)
  bool hastened = false;                 // TickInput::hasten moved the touch-down (false: refused)

  std::int64_t tick = 0;
  double time = 0;                       // tick * T
  GaitPhase phase = GaitPhase::Standing;
  Support support = Support::Both;       // ZMP support the phase ends on

  Eigen::Vector3d com = Eigen::Vector3d::Zero();            // world; z = z_c
  // The first preview stage's COM (world x, y): the cart-table plan, which is `com` without the
  // multibody correction (zmp_correction); equal to com.head<2>() when there is none.
  Eigen::Vector2d cart_table_com = Eigen::Vector2d::Zero();
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector2d com_jerk = Eigen::Vector2d::Zero();        // u(k) applied after this tick
  Eigen::Vector2d zmp_reference = Eigen::Vector2d::Zero();   // p_ref(k)
  Eigen::Vector2d zmp_model = Eigen::Vector2d::Zero();       // C x(k), cart-table ZMP

  FootState left_foot, right_foot;                           // world
  Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();   // torso frame in world

  LegAngles left_leg{}, right_leg{};     // IK convention; held at the last valid value on failure
  std::array<double, 12> servo_angles{}; // servo convention (rad), servo IDs 7..18 in order
  // Links: how far the mass model's COM of this pose is from `com` (horizontal, m) after the
  // corrections; 0 with the lumped model.
  double com_model_residual = 0;
};

class WalkingPatternGenerator {
 public:
  // Validates every part, solves the DARE, and checks that the standing pose and the extreme
  // steps allowed by the limits are reachable by the legs.
  static Result<WalkingPatternGenerator> create(const PatternGeneratorParams& params);

  // Standing at rest, feet at walk_frame (+) (0, +-d), COM above their midpoint; tick 0.
  void reset(const Pose2D& walk_frame = {});

  TickOutput tick(const TickInput& input);

  const PatternGeneratorParams& params() const { return params_; }
  const PreviewController& preview() const { return preview_; }
  const FootstepPlanner& planner() const { return planner_; }
  double period() const { return params_.preview.model.period; }
  std::int64_t next_tick() const { return tick_; }

 private:
  // Torso pose for a COM position and torso yaw.
  Eigen::Isometry3d torso_pose(const Eigen::Vector2d& com_xy, double yaw) const;
  // The legs for the feet from a torso placed for `com_xy` (+ torso_shift_ with the Links model,
  // which it then updates); returns the residual COM error of the Links model (0 with Lumped).
  double place_torso(const Eigen::Vector2d& com_xy, double yaw, const FootState& left, const FootState& right,
                     Eigen::Isometry3d& torso, IkResult& l, IkResult& r);
  // A retarget's landing is reachable by its leg (IK) from the torso now and above the stance foot.
  bool landing_reachable(const StepRetarget& r) const;
  // Both legs' IK for the feet seen from `torso`.
  void solve_legs(const Eigen::Isometry3d& torso, const FootState& left, const FootState& right, IkResult& l,
                  IkResult& r) const;
  // Both feet of a plan sample: grounded, or the swing foot along its trajectory.
  void feet_at(const GaitSample& g, FootState& left, FootState& right) const;
  // ZmpCorrection::Multibody: fills correction_ref_x_/y_ with p_ref - multibody ZMP along the plan rolled
  // ahead from the cart-table states x, y (this tick's, before their step) from time t.
  void multibody_correction_reference(double t, const PreviewAxisState& x, const PreviewAxisState& y);
  void settle_correction();  // reset(): the correction settled on the standing reference

  PatternGeneratorParams params_;
  PreviewController preview_;
  FootstepPlanner planner_;
  LegJointLimits limits_;
  PreviewAxisState axis_x_, axis_y_;
  std::vector<double> ref_x_, ref_y_;
  std::int64_t tick_ = 0;
  LegAngles last_left_{}, last_right_{};
  Eigen::Vector2d torso_shift_ = Eigen::Vector2d::Zero();  // Links: the torso's offset from the lumped placement
  // ZmpCorrection::Multibody: the second stage's state, its reference, and the rolled-ahead poses.
  PreviewAxisState correction_x_, correction_y_;
  std::vector<double> correction_ref_x_, correction_ref_y_;
  std::vector<BodyMassPoints> ahead_points_;
  int correction_steps_ = 0;  // M = round(multibody_horizon / T)
};

}  // namespace darwin::controller
