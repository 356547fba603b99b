#include "darwin/controller/state_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "darwin/controller/walking_pattern_generator.hpp"

namespace darwin::controller {
namespace {

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

bool finite_positive(double v) { return std::isfinite(v) && v > 0; }
bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0; }

// Sum of mass * position of one leg's four lumps, torso frame.
Eigen::Vector3d leg_moment(const ComModelParams& p, const LegGeometry& g, Foot side, const LegAngles& q) {
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d R1 = rot_z(q[0]) * rot_x(q[1]) * rot_y(q[2]);
  const Eigen::Matrix3d R2 = R1 * rot_y(q[3]);
  const Eigen::Vector3d hip = g.hip(side);
  const Eigen::Vector3d knee = hip + R1 * (g.thigh * down);
  const Eigen::Vector3d ankle = knee + R2 * (g.calf * down);
  return p.leg_mass[0] * hip + p.leg_mass[1] * (hip + p.thigh_com_fraction * (knee - hip)) +
         p.leg_mass[2] * (knee + p.shank_com_fraction * (ankle - knee)) + p.leg_mass[3] * ankle;
}

bool finite(const Pose2D& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

}  // namespace

// ---------------------------------------------------------------------------------------------
AttitudeFilter::AttitudeFilter(double period_s, double time_constant_s)
    : alpha_(time_constant_s / (time_constant_s + period_s)), dt_(period_s), tau_(time_constant_s) {}

Result<AttitudeFilter> AttitudeFilter::create(double period_s, double time_constant_s) {
  if (!finite_positive(period_s)) return Error{"attitude filter: period must be positive"};
  if (!finite_positive(time_constant_s)) return Error{"attitude filter: time constant must be positive"};
  return AttitudeFilter(period_s, time_constant_s);
}

void AttitudeFilter::update(const Eigen::Vector3d& f, const Eigen::Vector3d& w) {
  const double roll_acc = std::atan2(f.y(), f.z());
  const double pitch_acc = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  if (!initialised_) {
    roll_ = roll_acc, pitch_ = pitch_acc, initialised_ = true;
  } else {
    roll_ = alpha_ * (roll_ + w.x() * dt_) + (1 - alpha_) * roll_acc;
    pitch_ = alpha_ * (pitch_ + w.y() * dt_) + (1 - alpha_) * pitch_acc;
  }
  // Specific force in the heading frame: Ry(pitch) Rx(roll) f.
  const double cr = std::cos(roll_), sr = std::sin(roll_), cp = std::cos(pitch_), sp = std::sin(pitch_);
  const double y1 = cr * f.y() - sr * f.z(), z1 = sr * f.y() + cr * f.z();
  ax_ = cp * f.x() + sp * z1;
  ay_ = y1;
}

double AttitudeFilter::tilt() const {
  return std::acos(std::clamp(std::cos(roll_) * std::cos(pitch_), -1.0, 1.0));
}

// ---------------------------------------------------------------------------------------------
double ComModelParams::total_mass() const {
  double m = upper_body_mass;
  for (double l : leg_mass) m += 2 * l;
  return m;
}

std::string validate(const ComModelParams& p) {
  if (!finite_positive(p.upper_body_mass)) return "COM model: upper body mass must be positive";
  if (!p.upper_body_com.allFinite()) return "COM model: upper body COM must be finite";
  for (double m : p.leg_mass)
    if (!finite_nonneg(m)) return "COM model: leg masses must be >= 0";
  for (double f : {p.thigh_com_fraction, p.shank_com_fraction})
    if (!std::isfinite(f) || f < 0 || f > 1) return "COM model: COM fractions must be in [0, 1]";
  return {};
}

Eigen::Vector3d com_in_torso(const ComModelParams& p, const LegGeometry& g, const LegAngles& left,
                             const LegAngles& right) {
  const Eigen::Vector3d m = p.upper_body_mass * p.upper_body_com + leg_moment(p, g, Foot::Left, left) +
                            leg_moment(p, g, Foot::Right, right);
  return m / p.total_mass();
}

Eigen::Vector3d calibrate_upper_body_com(const ComModelParams& p, const LegGeometry& g,
                                         const LegAngles& left, const LegAngles& right,
                                         const Eigen::Vector3d& target) {
  const Eigen::Vector3d legs = leg_moment(p, g, Foot::Left, left) + leg_moment(p, g, Foot::Right, right);
  return (p.total_mass() * target - legs) / p.upper_body_mass;
}

void servo_to_leg_angles(const std::array<double, 12>& servo, LegAngles& left, LegAngles& right) {
  for (const LegServoInfo& s : leg_servo_table()) {
    const double ik = servo_to_ik_angle(s.side, s.joint, servo[static_cast<std::size_t>(s.id - 7)]);
    (s.side == Foot::Left ? left : right)[static_cast<std::size_t>(s.joint)] = ik;
  }
}

// ---------------------------------------------------------------------------------------------
std::string validate(const ComFilterParams& p) {
  if (!finite_positive(p.com_height)) return "COM filter: com_height (z_c) must be positive";
  if (!finite_positive(p.period)) return "COM filter: period must be positive";
  if (!finite_positive(p.gravity)) return "COM filter: gravity must be positive";
  if (!finite_positive(p.accel_noise)) return "COM filter: accel_noise must be positive";
  if (!finite_nonneg(p.zmp_offset_noise)) return "COM filter: zmp_offset_noise must be >= 0";
  for (double v : {p.com_noise, p.accelerometer_noise, p.zmp_noise})
    if (!finite_positive(v)) return "COM filter: measurement noises must be positive";
  if (!finite_nonneg(p.initial_velocity_std) || !finite_nonneg(p.initial_offset_std))
    return "COM filter: initial standard deviations must be >= 0";
  return {};
}

ComKalmanFilter::ComKalmanFilter(const ComFilterParams& p) : params_(p) {
  w2_ = p.gravity / p.com_height;
  const double w = std::sqrt(w2_), T = p.period;
  const double ch = std::cosh(w * T), sh = std::sinh(w * T);
  // c' = ch c + sh/w c_dot + (1 - ch)(p + d), c_dot' = w sh c + ch c_dot - w sh (p + d), d' = d.
  A_ << ch, sh / w, 1 - ch,  //
      w * sh, ch, -w * sh,   //
      0, 0, 1;
  B_ << 1 - ch, -w * sh, 0;
  const Eigen::Vector3d G(T * T / 2, T, 0);
  Q_ = p.accel_noise * p.accel_noise * G * G.transpose();
  Q_(2, 2) = p.zmp_offset_noise * p.zmp_offset_noise * T;
}

Result<ComKalmanFilter> ComKalmanFilter::create(const ComFilterParams& p) {
  if (auto e = validate(p); !e.empty()) return Error{e};
  return ComKalmanFilter(p);
}

void ComKalmanFilter::initialise(double position) {
  x_ = Vec(position, 0, 0);
  P_.setZero();
  P_(0, 0) = params_.com_noise * params_.com_noise;
  P_(1, 1) = params_.initial_velocity_std * params_.initial_velocity_std;
  P_(2, 2) = params_.initial_offset_std * params_.initial_offset_std;
  initialised_ = true;
}

void ComKalmanFilter::predict(double zmp_input) {
  x_ = A_ * x_ + B_ * zmp_input;
  P_ = A_ * P_ * A_.transpose() + Q_;
}

void ComKalmanFilter::scalar_update(const Eigen::RowVector3d& H, double innovation, double variance) {
  const Vec PHt = P_ * H.transpose();
  const double S = H.dot(PHt) + variance;
  if (!(S > 0)) return;
  const Vec K = PHt / S;
  x_ += K * innovation;
  // Joseph form: stays symmetric positive semi-definite.
  const Mat IKH = Mat::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + variance * K * K.transpose();
}

void ComKalmanFilter::update_position(double measured_com) {
  const Eigen::RowVector3d H(1, 0, 0);
  scalar_update(H, measured_com - H.dot(x_), params_.com_noise * params_.com_noise);
}

void ComKalmanFilter::update_acceleration(double acceleration, double zmp_input) {
  const Eigen::RowVector3d H(w2_, 0, -w2_);
  const double predicted = H.dot(x_) - w2_ * zmp_input;
  scalar_update(H, acceleration - predicted, params_.accelerometer_noise * params_.accelerometer_noise);
}

void ComKalmanFilter::update_zmp(double measured_zmp, double zmp_input) {
  const Eigen::RowVector3d H(0, 0, 1);
  scalar_update(H, measured_zmp - zmp_input - x_(2), params_.zmp_noise * params_.zmp_noise);
}

// ---------------------------------------------------------------------------------------------
std::string validate(const StateEstimatorParams& p) {
  if (auto e = validate(p.filter); !e.empty()) return "state estimator: " + e;
  if (!finite_positive(p.attitude_time_constant))
    return "state estimator: attitude time constant must be positive";
  if (auto e = validate(p.leg); !e.empty()) return "state estimator: " + e;
  if (auto e = validate(p.com); !e.empty()) return "state estimator: " + e;
  if (!finite_nonneg(p.fsr_min_total)) return "state estimator: fsr_min_total must be >= 0";
  if (!std::isfinite(p.fsr_single_support_share) || p.fsr_single_support_share <= 0.5 ||
      p.fsr_single_support_share > 1)
    return "state estimator: fsr_single_support_share must be in (0.5, 1]";
  return {};
}

EstimatorPlan plan_of(const TickOutput& out) {
  EstimatorPlan p;
  p.support = out.phase == GaitPhase::SingleSupport ? out.support : Support::Both;
  p.left_foot = {out.left_foot.position.x(), out.left_foot.position.y(), out.left_foot.yaw};
  p.right_foot = {out.right_foot.position.x(), out.right_foot.position.y(), out.right_foot.yaw};
  p.zmp = out.zmp_reference;
  return p;
}

const char* to_string(EstimatorStatus s) {
  switch (s) {
    case EstimatorStatus::Ok: return "ok";
    case EstimatorStatus::NonFiniteInput: return "non-finite input";
  }
  return "?";
}

Result<StateEstimator> StateEstimator::create(const StateEstimatorParams& params) {
  if (auto e = validate(params); !e.empty()) return Error{e};
  auto a = AttitudeFilter::create(params.filter.period, params.attitude_time_constant);
  auto f = ComKalmanFilter::create(params.filter);
  if (!a) return Error{a.error()};
  if (!f) return Error{f.error()};
  return StateEstimator(params, *a, *f, *f);
}

StateEstimator::StateEstimator(const StateEstimatorParams& p, AttitudeFilter a, ComKalmanFilter fx,
                               ComKalmanFilter fy)
    : params_(p), attitude_(a), fx_(fx), fy_(fy) {}

void StateEstimator::reset() {
  attitude_.reset();
  fx_ = ComKalmanFilter::create(params_.filter).value();
  fy_ = fx_;
  last_input_.setZero();
  est_ = {};
}

EstimatorStatus StateEstimator::update(const EstimatorSensors& s, const EstimatorPlan& plan) {
  // ---- input checks (nothing changes on failure)
  for (double v : s.servo_angles)
    if (!std::isfinite(v)) return EstimatorStatus::NonFiniteInput;
  if (!finite(plan.left_foot) || !finite(plan.right_foot) || !plan.zmp.allFinite())
    return EstimatorStatus::NonFiniteInput;
  if (s.imu_valid && (!s.angular_rate.allFinite() || !s.specific_force.allFinite()))
    return EstimatorStatus::NonFiniteInput;
  const bool fsr_present = s.left.valid && s.right.valid;
  if (fsr_present && (!s.left.cop.allFinite() || !s.right.cop.allFinite() || !std::isfinite(s.left.force) ||
                      !std::isfinite(s.right.force)))
    return EstimatorStatus::NonFiniteInput;

  // ---- 1. attitude
  if (s.imu_valid) attitude_.update(s.specific_force, s.angular_rate);

  // ---- 2. support and load share
  const double fl = std::max(0.0, fsr_present ? s.left.force : 0.0);
  const double fr = std::max(0.0, fsr_present ? s.right.force : 0.0);
  const bool fsr_loaded = fsr_present && fl + fr >= params_.fsr_min_total && fl + fr > 0;
  Support support = plan.support;
  double share;  // left
  if (fsr_loaded) {
    share = fl / (fl + fr);
    const double r = params_.fsr_single_support_share;
    support = share >= r ? Support::Left : share <= 1 - r ? Support::Right : Support::Both;
    if (support != Support::Both) share = support == Support::Left ? 1.0 : 0.0;
  } else if (support == Support::Left || support == Support::Right) {
    share = support == Support::Left ? 1.0 : 0.0;
  } else {
    // Double support from the plan: where the planned ZMP lies between the two soles.
    const Eigen::Vector2d cl(plan.left_foot.x, plan.left_foot.y), cr(plan.right_foot.x, plan.right_foot.y);
    const Eigen::Vector2d lr = cl - cr;
    const double n2 = lr.squaredNorm();
    share = n2 > 1e-12 ? std::clamp((plan.zmp - cr).dot(lr) / n2, 0.0, 1.0) : 0.5;
  }

  // ---- 3. trunk pose from the legs (feet flat at their planned poses) and the attitude
  LegAngles ql{}, qr{};
  servo_to_leg_angles(s.servo_angles, ql, qr);
  const Eigen::Isometry3d sole_l = leg_forward_kinematics(Foot::Left, ql, params_.leg);
  const Eigen::Isometry3d sole_r = leg_forward_kinematics(Foot::Right, qr, params_.leg);
  // Trunk orientation that puts each sole flat at its planned heading.
  const Eigen::Matrix3d Rl = rot_z(plan.left_foot.yaw) * sole_l.linear().transpose();
  const Eigen::Matrix3d Rr = rot_z(plan.right_foot.yaw) * sole_r.linear().transpose();
  const double yaw_l = std::atan2(Rl(1, 0), Rl(0, 0)), yaw_r = std::atan2(Rr(1, 0), Rr(0, 0));
  const double yaw = wrap_angle(yaw_r + share * wrap_angle(yaw_l - yaw_r));
  Eigen::Matrix3d R;
  if (attitude_.initialised()) {
    R = rot_z(yaw) * rot_y(attitude_.pitch()) * rot_x(attitude_.roll());
  } else {
    R = share >= 0.5 ? Rl : Rr;  // no IMU yet: the kinematic attitude of the more loaded leg
  }
  const Eigen::Vector3d pl(plan.left_foot.x, plan.left_foot.y, 0), pr(plan.right_foot.x, plan.right_foot.y, 0);
  const Eigen::Vector3d torso_l = pl - R * sole_l.translation();
  const Eigen::Vector3d torso_r = pr - R * sole_r.translation();
  Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();
  torso.linear() = R;
  torso.translation() = share * torso_l + (1 - share) * torso_r;
  const Eigen::Vector3d com_t = com_in_torso(params_.com, params_.leg, ql, qr);
  const Eigen::Vector3d com_w = torso * com_t;

  // ---- 4. trunk acceleration in the walk frame
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const Eigen::Vector2d acc(cy * attitude_.accel_forward() - sy * attitude_.accel_left(),
                            sy * attitude_.accel_forward() + cy * attitude_.accel_left());

  // ---- FSR ZMP (walk frame, from the planned feet)
  Eigen::Vector2d zmp_fsr = Eigen::Vector2d::Zero();
  if (fsr_loaded) {
    auto place = [](const Pose2D& f, const Eigen::Vector2d& cop) {
      const Pose2D p = f.compose({cop.x(), cop.y(), 0});
      return Eigen::Vector2d(p.x, p.y);
    };
    zmp_fsr = (fl * place(plan.left_foot, s.left.cop) + fr * place(plan.right_foot, s.right.cop)) / (fl + fr);
  }

  // ---- 5. LIPM Kalman filter per axis
  const bool measured_input = params_.zmp_input == StateEstimatorParams::ZmpInput::Measured && fsr_loaded;
  const Eigen::Vector2d p_in = measured_input ? zmp_fsr : plan.zmp;
  ComKalmanFilter* f[2] = {&fx_, &fy_};
  for (int i = 0; i < 2; ++i) {
    if (!f[i]->initialised()) {
      f[i]->initialise(com_w(i));
    } else {
      f[i]->predict(last_input_(i));
      f[i]->update_position(com_w(i));
    }
    if (params_.use_accelerometer && s.imu_valid) f[i]->update_acceleration(acc(i), p_in(i));
    if (fsr_loaded && !measured_input) f[i]->update_zmp(zmp_fsr(i), p_in(i));
  }
  last_input_ = p_in;

  // ---- output
  est_.valid = true;
  est_.roll = attitude_.initialised() ? attitude_.roll() : std::atan2(R(2, 1), R(2, 2));
  est_.pitch = attitude_.initialised() ? attitude_.pitch() : std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  est_.support = support;
  est_.support_from_fsr = fsr_loaded;
  est_.load_left = share;
  est_.torso = torso;
  est_.com_in_torso = com_t;
  est_.com_kinematic = com_w;
  for (int i = 0; i < 2; ++i) {
    est_.com(i) = f[i]->position();
    est_.com_velocity(i) = f[i]->velocity();
    est_.com_acceleration(i) = f[i]->acceleration(p_in(i));
    est_.zmp_offset(i) = f[i]->zmp_offset();
  }
  est_.trunk_acceleration = acc;
  est_.zmp_from_fsr = fsr_loaded;
  est_.zmp = fsr_loaded ? zmp_fsr : Eigen::Vector2d(fx_.zmp(p_in(0)), fy_.zmp(p_in(1)));
  return EstimatorStatus::Ok;
}

}  // namespace darwin::controller
