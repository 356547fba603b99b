#include "darwin/controller/walking_pattern_generator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace darwin::controller {
namespace {

Eigen::Isometry3d foot_pose(const FootState& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(f.yaw, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = f.position;
  return T;
}

// The torso's heading: midway between the feet's.
double torso_yaw(const FootState& left, const FootState& right) {
  return wrap_angle(left.yaw + wrap_angle(right.yaw - left.yaw) / 2);
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

const char* to_string(TickStatus s) {
  switch (s) {
    case TickStatus::Ok: return "ok";
    case TickStatus::IkFailed: return "leg IK failed (joint angles held)";
    case TickStatus::PlanTooShort: return "footstep plan shorter than the preview horizon";
  }
  return "?";
}

Eigen::Isometry3d WalkingPatternGenerator::torso_pose(const Eigen::Vector2d& com, double yaw) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(params_.torso_pitch, Eigen::Vector3d::UnitY()))
                   .matrix();
  T.translation() = Eigen::Vector3d(com.x(), com.y(), params_.preview.model.com_height) -
                    T.linear() * params_.com_offset;
  return T;
}

Result<WalkingPatternGenerator> WalkingPatternGenerator::create(const PatternGeneratorParams& in) {
  PatternGeneratorParams p = in;
  for (const std::string& err : {validate(p.zmp), validate(p.swing), validate(p.leg),
                                 validate_descent(p.swing, p.planner.timing.single_support)})
    if (!err.empty()) return Error{err};
  if (!p.com_offset.allFinite()) return Error{"pattern generator: com_offset must be finite"};
  const bool links = p.com_model == PatternGeneratorParams::ComModel::Links;
  const bool correcting = p.zmp_correction == PatternGeneratorParams::ZmpCorrection::Multibody;
  if (links && (p.com_iterations < 1 || p.com_iterations > 10)) return Error{"pattern generator: com_iterations must be in 1..10"};
  if (correcting) {
    if (links) return Error{"pattern generator: the multibody ZMP correction needs the lumped COM model"};
    if (!std::isfinite(p.multibody_horizon) || p.multibody_horizon < 2 * p.preview.model.period ||
        p.multibody_horizon > p.preview.horizon)
      return Error{"pattern generator: multibody_horizon must be within [2 T, the preview horizon]"};
  }
  if (links || correcting) {  // both use the mass model with the arms and head as held
    for (const double a : p.upper_body)
      if (!std::isfinite(a)) return Error{"pattern generator: upper_body angles must be finite"};
    if (!(p.body.total_mass() > 0)) return Error{"pattern generator: the body mass model has no mass"};
  }
  if (!std::isfinite(p.torso_pitch) || std::abs(p.torso_pitch) > 0.6)
    return Error{"pattern generator: torso_pitch must be within +-0.6 rad"};
  if (!std::isfinite(p.reach_margin) || p.reach_margin < 0)
    return Error{"pattern generator: reach_margin must be >= 0"};

  auto preview = PreviewController::create(p.preview);
  if (!preview) return Error{preview.error()};
  // The preview needs p_ref up to N*T ahead (the multibody correction's roll-ahead another
  // multibody_horizon); keep one more step period planned than that.
  p.planner.plan_ahead = std::max(p.planner.plan_ahead, p.preview.horizon + (correcting ? p.multibody_horizon : 0.0) +
                                                            2 * p.planner.timing.period());
  auto planner = FootstepPlanner::create(p.planner);
  if (!planner) return Error{planner.error()};

  WalkingPatternGenerator g;
  g.params_ = p;
  g.preview_ = std::move(*preview);
  g.planner_ = std::move(*planner);
  g.limits_ = LegJointLimits::from_reference(p.limits);
  const std::size_t n = static_cast<std::size_t>(g.preview_.horizon_steps()) + 1;
  // The multibody roll-ahead steps the plan M + 1 times, each step reading N + 1 references.
  g.correction_steps_ = correcting ? static_cast<int>(std::lround(p.multibody_horizon / p.preview.model.period)) : 0;
  const std::size_t ahead = correcting ? static_cast<std::size_t>(g.correction_steps_) + 1 : 0;
  g.ref_x_.assign(n + ahead, 0.0);
  g.ref_y_.assign(n + ahead, 0.0);
  if (correcting) {
    g.correction_ref_x_.assign(n, 0.0);
    g.correction_ref_y_.assign(n, 0.0);
    g.ahead_points_.resize(ahead + 1);
  }

  // Reach check around a COM at the origin (upright walk frame).
  const double d = p.planner.half_separation;
  const auto& lim = p.planner.limits;
  const double m = p.reach_margin;
  const double reach_x = std::max(lim.max_forward, lim.max_backward) / 2 + m;
  const Eigen::Isometry3d torso = g.torso_pose(Eigen::Vector2d::Zero(), 0.0);
  struct Probe {
    const char* what;
    double x, y_out, z, yaw;
  };
  const Probe probes[] = {
      {"standing", 0, 0, 0, 0},
      {"max_forward/backward step", reach_x, 0, 0, 0},
      {"max_forward/backward step", -reach_x, 0, 0, 0},
      {"max_lateral step", 0, lim.max_lateral / 2 + m, 0, 0},
      {"max_turn step", 0, 0, 0, lim.max_turn / 2},
      {"max_turn step", 0, 0, 0, -lim.max_turn / 2},
      {"swing lift height", 0, 0, p.swing.lift_height, 0},
  };
  for (const Probe& pr : probes) {
    for (Foot f : {Foot::Left, Foot::Right}) {
      FootState fs;
      fs.position = {pr.x, side_sign(f) * (d + pr.y_out), pr.z};
      fs.yaw = pr.yaw;
      const IkResult ik = leg_inverse_kinematics(f, torso.inverse() * foot_pose(fs), p.leg, &g.limits_);
      if (!ik.ok()) {
        std::string msg = "pattern generator: ";
        msg += pr.what;
        msg += " unreachable for the ";
        msg += to_string(f);
        msg += " leg (";
        msg += to_string(ik.status);
        if (ik.status == IkStatus::JointLimit) {
          msg += ": ";
          msg += to_string(static_cast<LegJoint>(ik.joint));
        }
        msg += ")";
        msg += fmt("; hip %.4f m above the sole with z_c %.3f m, com_offset.z %.3f m",
                         p.preview.model.com_height - p.com_offset.z() + p.leg.hip_z,
                         p.preview.model.com_height, p.com_offset.z());
        return Error{msg};
      }
    }
  }
  g.reset();
  return g;
}

void WalkingPatternGenerator::reset(const Pose2D& w) {
  planner_.reset(w);
  axis_x_ = preview_.rest_state(w.x);
  axis_y_ = preview_.rest_state(w.y);
  tick_ = 0;
  torso_shift_.setZero();
  correction_x_ = preview_.rest_state(0.0);
  correction_y_ = preview_.rest_state(0.0);
  const GaitSample g = planner_.sample(0.0);
  const Eigen::Isometry3d torso = torso_pose({w.x, w.y}, w.yaw);
  const auto l = leg_inverse_kinematics(Foot::Left, torso.inverse() * foot_pose(grounded(g.left)),
                                        params_.leg, &limits_);
  const auto r = leg_inverse_kinematics(Foot::Right, torso.inverse() * foot_pose(grounded(g.right)),
                                        params_.leg, &limits_);
  last_left_ = l.q;
  last_right_ = r.q;
  if (params_.zmp_correction == PatternGeneratorParams::ZmpCorrection::Multibody) settle_correction();
}

void WalkingPatternGenerator::settle_correction() {
  // Standing, the correction's reference does not change; the correction would settle on it over the
  // first seconds, moving a torso that stands still by the lumped-vs-link COM offset. Settle it now,
  // so that the standing pose of the first tick (what the start-up glides to) is the one every walk
  // ends in. Linear and stable, so this converges; the cap only bounds the work.
  const double T = period();
  sample_zmp_reference(planner_, params_.zmp, 0.0, T, ref_x_, ref_y_);
  multibody_correction_reference(0.0, axis_x_, axis_y_);
  constexpr int kMaxTicks = 5000;
  constexpr double kSettled = 1e-10;  // m, m/s, m/s^2 and summed m per tick
  for (int k = 0; k < kMaxTicks; ++k) {
    const PreviewAxisState bx = correction_x_, by = correction_y_;
    preview_.step(correction_x_, correction_ref_x_);
    preview_.step(correction_y_, correction_ref_y_);
    const double change = (correction_x_.x - bx.x).lpNorm<Eigen::Infinity>() + (correction_y_.x - by.x).lpNorm<Eigen::Infinity>() +
                          std::abs(correction_x_.error_sum - bx.error_sum) + std::abs(correction_y_.error_sum - by.error_sum);
    if (change < kSettled) break;
  }
}

bool WalkingPatternGenerator::landing_reachable(const StepRetarget& r) const {
  const auto& steps = planner_.steps();
  const auto it = std::find_if(steps.begin(), steps.end(), [&r](const Footstep& s) { return s.index == r.index; });
  if (it == steps.end()) return false;
  Pose2D landing = it->to;
  landing.x = r.to.x(), landing.y = r.to.y();
  const Eigen::Isometry3d foot = foot_pose(grounded(landing));
  // The landing leg from the torso where it is now (the farthest it will be: the COM then moves
  // towards the new foot) and from a torso above the stance foot (the COM at its far end of the sway).
  const double yaw = it->stance.yaw;
  for (const Eigen::Vector2d& com : {Eigen::Vector2d(axis_x_.x(0), axis_y_.x(0)), Eigen::Vector2d(it->stance.x, it->stance.y)}) {
    const IkResult ik = leg_inverse_kinematics(it->swing, torso_pose(com, yaw).inverse() * foot, params_.leg, &limits_);
    if (!ik.ok()) return false;
  }
  return true;
}

void WalkingPatternGenerator::solve_legs(const Eigen::Isometry3d& torso, const FootState& left, const FootState& right,
                                         IkResult& l, IkResult& r) const {
  const Eigen::Isometry3d inv = torso.inverse();
  l = leg_inverse_kinematics(Foot::Left, inv * foot_pose(left), params_.leg, &limits_);
  r = leg_inverse_kinematics(Foot::Right, inv * foot_pose(right), params_.leg, &limits_);
}

double WalkingPatternGenerator::place_torso(const Eigen::Vector2d& com_xy, double yaw, const FootState& left,
                                            const FootState& right, Eigen::Isometry3d& torso, IkResult& l, IkResult& r) {
  auto solve = [&](const Eigen::Vector2d& shift) {
    torso = torso_pose(com_xy + shift, yaw);
    solve_legs(torso, left, right, l, r);
  };
  if (params_.com_model == PatternGeneratorParams::ComModel::Lumped) {
    solve(Eigen::Vector2d::Zero());
    return 0.0;
  }
  // Fixed-point iteration on the torso's horizontal shift: the whole-body COM moves ~0.7 m per metre
  // of torso, so each step removes ~70 % of the error; warm-started from the last tick's shift.
  auto com_error = [&]() -> Eigen::Vector2d {
    return com_xy - (torso * body_com(params_.body, with_legs(params_.upper_body, to_servo_angles(l.q, r.q)))).head<2>();
  };
  solve(torso_shift_);
  for (int i = 0; i < params_.com_iterations && l.ok() && r.ok(); ++i) {
    torso_shift_ += com_error();
    solve(torso_shift_);
  }
  return l.ok() && r.ok() ? com_error().norm() : 0.0;
}

void WalkingPatternGenerator::feet_at(const GaitSample& g, FootState& left, FootState& right) const {
  left = grounded(g.left);
  right = grounded(g.right);
  if (g.phase == GaitPhase::SingleSupport && g.step) {
    FootState& sw = g.step->swing == Foot::Left ? left : right;
    sw = swing_foot(g.step->from, g.step->to, g.elapsed, g.duration, params_.swing);
  }
}

void WalkingPatternGenerator::multibody_correction_reference(double t, const PreviewAxisState& x, const PreviewAxisState& y) {
  const double T = period();
  const std::size_t M = static_cast<std::size_t>(correction_steps_);
  const std::size_t N1 = static_cast<std::size_t>(preview_.horizon_steps()) + 1;
  // The cart-table plan rolled ahead (no supervisory term: its future is unknown), and the whole
  // body's mass points along it.
  PreviewAxisState ax = x, ay = y;
  std::size_t hint = 0;
  LegAngles last_l = last_left_, last_r = last_right_;
  for (std::size_t j = 0; j < M + 2; ++j) {
    const Eigen::Vector2d com(ax.x(0), ay.x(0));
    if (j <= M) {  // the last pose needs no step after it
      preview_.step(ax, std::span<const double>(ref_x_).subspan(j, N1));
      preview_.step(ay, std::span<const double>(ref_y_).subspan(j, N1));
    }
    const GaitSample g = planner_.sample(t + static_cast<double>(j) * T, &hint);
    FootState left, right;
    feet_at(g, left, right);
    const Eigen::Isometry3d torso = torso_pose(com, torso_yaw(left, right));
    IkResult l, r;
    solve_legs(torso, left, right, l, r);
    if (l.ok()) last_l = l.q;  // an unreachable pose ahead holds the legs, as tick() does
    if (r.ok()) last_r = r.q;
    ahead_points_[j] = body_mass_points(params_.body, with_legs(params_.upper_body, to_servo_angles(last_l, last_r)), torso);
  }
  const double g = params_.preview.model.gravity;
  for (std::size_t j = 1; j <= M; ++j) {
    const Eigen::Vector2d mb = multibody_zmp(params_.body, ahead_points_[j - 1], ahead_points_[j], ahead_points_[j + 1], T, g);
    const bool finite = mb.allFinite();
    correction_ref_x_[j] = finite ? ref_x_[j] - mb.x() : 0.0;
    correction_ref_y_[j] = finite ? ref_y_[j] - mb.y() : 0.0;
  }
  correction_ref_x_[0] = correction_ref_x_[1];
  correction_ref_y_[0] = correction_ref_y_[1];
  for (std::size_t j = M + 1; j < N1; ++j) correction_ref_x_[j] = correction_ref_y_[j] = 0.0;
}

TickOutput WalkingPatternGenerator::tick(const TickInput& in) {
  const double T = period();
  const double t = static_cast<double>(tick_) * T;
  TickOutput out;
  out.tick = tick_;
  out.time = t;
  out.command_status = planner_.update(t, in.command);
  if (in.step_out) out.stepped_out = planner_.step_out(t, in.step_out->swing, in.step_out->shift_duration);
  if (in.retarget) {
    if (landing_reachable(*in.retarget)) planner_.retarget(t, in.retarget->index, in.retarget->to);
    else out.retarget_refused = true;
  }
  if (in.hasten) out.hastened = planner_.hasten(t, in.hasten->index, in.hasten->t_touchdown);
  const bool covered = sample_zmp_reference(planner_, params_.zmp, t, T, ref_x_, ref_y_);

  const bool correcting = params_.zmp_correction == PatternGeneratorParams::ZmpCorrection::Multibody;
  if (correcting) multibody_correction_reference(t, axis_x_, axis_y_);
  Eigen::Vector3d x = axis_x_.x, y = axis_y_.x;
  out.cart_table_com = {x(0), y(0)};
  const auto sx = preview_.step(axis_x_, ref_x_, in.u_s.x());
  const auto sy = preview_.step(axis_y_, ref_y_, in.u_s.y());
  // ref buffers are sized N + 1 (or more) at construction, so both steps always succeed.
  if (correcting) {
    x += correction_x_.x, y += correction_y_.x;
    preview_.step(correction_x_, correction_ref_x_);
    preview_.step(correction_y_, correction_ref_y_);
  }
  const double zc = params_.preview.model.com_height;
  out.com = {x(0), y(0), zc};
  out.com_velocity = {x(1), y(1), 0};
  out.com_acceleration = {x(2), y(2), 0};
  out.com_jerk = {sx ? sx->jerk : 0.0, sy ? sy->jerk : 0.0};
  out.zmp_reference = {ref_x_[0], ref_y_[0]};
  out.zmp_model = {sx ? sx->zmp : 0.0, sy ? sy->zmp : 0.0};

  const GaitSample g = planner_.sample(t);
  out.phase = g.phase;
  out.support = g.to;
  feet_at(g, out.left_foot, out.right_foot);
  const double yaw = torso_yaw(out.left_foot, out.right_foot);
  IkResult l, r;
  out.com_model_residual = place_torso({x(0), y(0)}, yaw, out.left_foot, out.right_foot, out.torso, l, r);
  out.ik_left = l.status;
  out.ik_right = r.status;
  if (l.ok()) last_left_ = l.q;
  if (r.ok()) last_right_ = r.q;
  out.left_leg = last_left_;
  out.right_leg = last_right_;
  out.servo_angles = to_servo_angles(last_left_, last_right_);

  if (!covered) out.status = TickStatus::PlanTooShort;
  if (!l.ok() || !r.ok()) out.status = TickStatus::IkFailed;
  ++tick_;
  return out;
}

}  // namespace darwin::controller
