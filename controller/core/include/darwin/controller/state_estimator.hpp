#pragma once
// State estimator: what the controller believes about the robot after each bus read, the state X
// a supervisory layer works on. Fed once per control period with the present leg joint angles,
// the IMU (gyro rate, accelerometer specific force, trunk frame), optionally the FSR feet, and the
// plan of the same tick (support phase, planned foot poses, planned ZMP). Provides
//   * trunk roll / pitch (complementary filter, AttitudeFilter);
//   * the support foot (plan, overridden by the FSRs when one foot clearly carries the load);
//   * the measured COM (leg forward kinematics + attitude + a lumped-mass COM model) and its
//     Kalman-filtered position / velocity / acceleration per horizontal axis (ComKalmanFilter);
//   * the trunk's horizontal acceleration in the walk frame, gravity removed;
//   * the measured ZMP (FSR centre of pressure, else the cart-table ZMP of the estimated state).
// Frames: the walk frame is the pattern generator's world frame (x forward, y left, z up, ground at
// z = 0). Construction validates the parameters (Result<T>); update() never throws, never
// allocates and reports bad input through a status code (the state is then left unchanged).
#include <Eigen/Geometry>
#include <array>
#include <string>

#include "darwin/controller/footstep_planner.hpp"
#include "darwin/controller/leg_kinematics.hpp"
#include "darwin/controller/result.hpp"
#include "darwin/controller/types.hpp"

namespace darwin::controller {

struct TickOutput;

// ---------------------------------------------------------------------------------------------
// Trunk attitude from the IMU alone: gyro rates integrated, pulled towards the accelerometer's
// gravity direction with a first-order blend alpha = tau / (tau + T). The first reading sets the
// attitude directly. Roll about the trunk x, pitch about y (pitch > 0 nose down); the world
// orientation is R = Ry(pitch) Rx(roll) (heading frame, yaw left to the caller). The body rates
// are used as Euler rates (small-angle approximation, as in the ROBOTIS gyro feedback).
class AttitudeFilter {
 public:
  // Rejects non-finite or non-positive period / time constant.
  static Result<AttitudeFilter> create(double period_s, double time_constant_s);

  // specific_force: accelerometer (m/s^2, reads +g up when at rest), rate: gyro (rad/s), trunk frame.
  void update(const Eigen::Vector3d& specific_force, const Eigen::Vector3d& rate);
  void reset() { initialised_ = false, roll_ = pitch_ = ax_ = ay_ = 0; }

  double roll() const { return roll_; }
  double pitch() const { return pitch_; }
  double tilt() const;  // angle between the trunk z axis and the vertical
  // Horizontal trunk acceleration (specific force rotated to the heading frame; its horizontal part
  // is the acceleration, gravity being vertical), m/s^2.
  double accel_forward() const { return ax_; }
  double accel_left() const { return ay_; }
  bool initialised() const { return initialised_; }
  double period() const { return dt_; }
  double time_constant() const { return tau_; }

 private:
  AttitudeFilter(double period_s, double time_constant_s);
  double alpha_ = 0, dt_ = 0, tau_ = 0;
  bool initialised_ = false;
  double roll_ = 0, pitch_ = 0, ax_ = 0, ay_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Lumped-mass COM model in the torso frame. The upper body (torso, head, arms: everything above the
// hips) is one mass at a fixed point of the torso frame; each leg carries four lumps at points that
// follow its joint angles: hip links (pelvis yaw + pelvis) at the hip, thigh at thigh_com_fraction
// from hip to knee, shank at shank_com_fraction from knee to ankle, ankle + foot at the ankle. The
// leg lumps are the ones of the servo compliance model (ComplianceParams); the upper-body numbers
// are the sums of the model's torso, neck, head and arm links (mass 1.665 kg, COM (-0.0230, 0,
// -0.0533) m from the torso origin). In the default standing crouch this gives a whole-body COM of
// (-0.0148, 0, -0.1223) m in the torso frame; the pattern generator assumes (-0.016, 0, -0.123).
// calibrate_upper_body_com() moves the upper-body point so that both agree in a reference pose;
// darwin-walk calibrates against the link-by-link body_com() (body_mass.hpp) of its standing pose with
// the arms as held, which the lumped legs (4 mm) and the zero-pose arms (6 mm) would otherwise miss.
struct ComModelParams {
  double upper_body_mass = 1.665;                       // kg
  Eigen::Vector3d upper_body_com{-0.0230, 0.0, -0.0533};  // torso frame, m
  std::array<double, 4> leg_mass{0.194, 0.119, 0.070, 0.246};  // per leg: hip, thigh, shank, ankle+foot
  double thigh_com_fraction = 0.68;
  double shank_com_fraction = 0.58;

  double total_mass() const;
};
std::string validate(const ComModelParams& p);  // empty when valid

// Whole-body COM in the torso frame for the given leg angles (IK convention).
Eigen::Vector3d com_in_torso(const ComModelParams& p, const LegGeometry& g, const LegAngles& left,
                             const LegAngles& right);
// The upper_body_com for which com_in_torso(reference pose) == target (everything else unchanged).
Eigen::Vector3d calibrate_upper_body_com(const ComModelParams& p, const LegGeometry& g,
                                         const LegAngles& left, const LegAngles& right,
                                         const Eigen::Vector3d& target);

// 12 servo angles (IDs 7..18, servo convention, rad) -> both legs' IK angles (inverse of
// to_servo_angles()).
void servo_to_leg_angles(const std::array<double, 12>& servo, LegAngles& left, LegAngles& right);

// ---------------------------------------------------------------------------------------------
// Kalman filter of one horizontal axis of the LIPM, state x = [c, c_dot, d]:
//   c_ddot = w^2 (c - p - d),  w^2 = g / z_c,
// p is the input ZMP (planned or measured) held over the period, d a ZMP offset (what the model
// misses: ZMP tracking error, a push, COM model bias) modelled as a random walk. The prediction is
// the exact discretisation over T. Process noise: a white COM acceleration of std accel_noise per
// period (on c, c_dot through [T^2/2, T]) plus the random walk of d (zmp_offset_noise^2 * T).
// With zmp_offset_noise = 0 and d starting at 0 it is the plain [c, c_dot] LIPM filter.
// Measurements (scalar, sequential): the kinematic COM (H = [1 0 0]); the trunk acceleration
// a = w^2 (c - p - d) (H = w^2 [1 0 -1]); a measured ZMP p_m = p + d (H = [0 0 1]).
struct ComFilterParams {
  double com_height = 0.20;         // z_c (m)
  double period = 0.01;             // T (s)
  double gravity = 9.81;
  double accel_noise = 2.0;         // m/s^2, process (unmodelled COM acceleration)
  double zmp_offset_noise = 0.05;   // m/sqrt(s), random walk of d; 0 = no offset state
  double com_noise = 0.001;         // m, kinematic COM measurement
  double accelerometer_noise = 0.5; // m/s^2, trunk acceleration measurement
  double zmp_noise = 0.01;          // m, measured (FSR) ZMP
  double initial_velocity_std = 0.1;  // m/s, at initialisation
  double initial_offset_std = 0.01;   // m, d at initialisation
};
std::string validate(const ComFilterParams& p);

class ComKalmanFilter {
 public:
  using Vec = Eigen::Vector3d;
  using Mat = Eigen::Matrix3d;

  static Result<ComKalmanFilter> create(const ComFilterParams& p);

  // Starts at position c with zero velocity and offset.
  void initialise(double position);
  bool initialised() const { return initialised_; }
  // One period with input ZMP p held constant.
  void predict(double zmp_input);
  void update_position(double measured_com);
  // acceleration: measured horizontal COM acceleration; zmp_input: the input ZMP of this instant.
  void update_acceleration(double acceleration, double zmp_input);
  void update_zmp(double measured_zmp, double zmp_input);

  double position() const { return x_(0); }
  double velocity() const { return x_(1); }
  double zmp_offset() const { return x_(2); }
  // LIPM acceleration of the estimate for the given input ZMP.
  double acceleration(double zmp_input) const { return w2_ * (x_(0) - zmp_input - x_(2)); }
  // Cart-table ZMP of the estimate: c - c_ddot / w^2 = p + d.
  double zmp(double zmp_input) const { return zmp_input + x_(2); }
  const Vec& state() const { return x_; }
  const Mat& covariance() const { return P_; }
  const Mat& transition() const { return A_; }
  const ComFilterParams& params() const { return params_; }

 private:
  explicit ComKalmanFilter(const ComFilterParams& p);
  void scalar_update(const Eigen::RowVector3d& H, double innovation, double variance);

  ComFilterParams params_;
  double w2_ = 0;
  Mat A_ = Mat::Identity(), Q_ = Mat::Zero();
  Vec B_ = Vec::Zero();
  Vec x_ = Vec::Zero();
  Mat P_ = Mat::Zero();
  bool initialised_ = false;
};

// ---------------------------------------------------------------------------------------------
struct StateEstimatorParams {
  ComFilterParams filter;            // period, z_c, g and the noise levels of both axes
  double attitude_time_constant = 0.5;  // s, complementary filter (the darwin-walk default)
  LegGeometry leg;
  ComModelParams com;
  // Input ZMP of the LIPM prediction: the planned one, or the FSR ZMP when present (then the FSR
  // ZMP is not used again as a measurement).
  enum class ZmpInput { Planned, Measured } zmp_input = ZmpInput::Planned;
  bool use_accelerometer = true;     // fuse the trunk acceleration as a COM acceleration
  double fsr_min_total = 2.0;        // N: below this the feet are not trusted (robot in the air)
  double fsr_single_support_share = 0.8;  // a foot carrying this share of the total is "the" support
};
std::string validate(const StateEstimatorParams& p);

struct FootPressure {
  bool valid = false;
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();  // centre of pressure in the sole frame (m)
  double force = 0;                               // total normal force (N)
};

// What the last bus read gave.
struct EstimatorSensors {
  std::array<double, 12> servo_angles{};  // present positions, servo IDs 7..18, servo convention (rad)
  bool imu_valid = true;
  Eigen::Vector3d angular_rate = Eigen::Vector3d::Zero();    // gyro, trunk frame (rad/s)
  Eigen::Vector3d specific_force{0, 0, 9.81};               // accelerometer, trunk frame (m/s^2)
  FootPressure left, right;               // FSR feet; used only when both are valid
};

// The plan of the same tick (walk frame).
struct EstimatorPlan {
  Support support = Support::Both;        // Left / Right in single support, Both otherwise
  Pose2D left_foot, right_foot;           // planned sole poses
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  // planned ZMP (the input of the LIPM)
};
// The plan of one pattern-generator tick: its feet, its ZMP reference and the single-support foot.
EstimatorPlan plan_of(const TickOutput& out);

enum class EstimatorStatus { Ok, NonFiniteInput };
const char* to_string(EstimatorStatus s);

struct StateEstimate {
  bool valid = false;                     // false until the first successful update
  double roll = 0, pitch = 0;             // trunk attitude (rad)
  Support support = Support::Both;        // support used for the kinematics
  bool support_from_fsr = false;
  double load_left = 0.5;                 // weight share of the left foot used for the kinematics
  Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();  // trunk pose, walk frame
  Eigen::Vector3d com_in_torso = Eigen::Vector3d::Zero();   // lumped-mass COM, torso frame
  Eigen::Vector3d com_kinematic = Eigen::Vector3d::Zero();  // measured COM, walk frame
  Eigen::Vector2d com = Eigen::Vector2d::Zero();            // filtered COM (x, y)
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_acceleration = Eigen::Vector2d::Zero();  // LIPM acceleration of the estimate
  Eigen::Vector2d zmp_offset = Eigen::Vector2d::Zero();        // d per axis
  Eigen::Vector2d trunk_acceleration = Eigen::Vector2d::Zero();  // IMU, walk frame, gravity removed
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();               // measured ZMP (walk frame)
  bool zmp_from_fsr = false;
};

class StateEstimator {
 public:
  static Result<StateEstimator> create(const StateEstimatorParams& params = {});

  void reset();
  // One control period. Non-finite joint angles, plan or (valid) IMU / FSR data: NonFiniteInput,
  // nothing changes.
  EstimatorStatus update(const EstimatorSensors& sensors, const EstimatorPlan& plan);

  const StateEstimate& estimate() const { return est_; }
  const AttitudeFilter& attitude() const { return attitude_; }
  const ComKalmanFilter& filter_x() const { return fx_; }
  const ComKalmanFilter& filter_y() const { return fy_; }
  const StateEstimatorParams& params() const { return params_; }

 private:
  StateEstimator(const StateEstimatorParams& p, AttitudeFilter a, ComKalmanFilter fx, ComKalmanFilter fy);

  StateEstimatorParams params_;
  AttitudeFilter attitude_;
  ComKalmanFilter fx_, fy_;
  Eigen::Vector2d last_input_ = Eigen::Vector2d::Zero();
  StateEstimate est_;
};

}  // namespace darwin::controller
