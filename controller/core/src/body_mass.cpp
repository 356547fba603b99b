#include "darwin/controller/body_mass.hpp"

#include <Eigen/Geometry>
#include <limits>

namespace darwin::controller {

namespace {

// darwin-op-model.md §5.1 / §5.2 are given in the world at the zero pose with the torso origin 0.3417 m
// above the soles; the torso frame is that world moved down by it.
constexpr double kTorsoHeight = 0.3417;

BodyLink link(int parent, Eigen::Vector3d anchor_world, Eigen::Vector3d axis, double mass, Eigen::Vector3d com_world) {
  const Eigen::Vector3d down(0, 0, kTorsoHeight);
  return {parent, anchor_world - down, axis.normalized(), mass, com_world - down};
}

}  // namespace

BodyMassModel::BodyMassModel() {
  const double s = 0.7071068;
  const Eigen::Vector3d hip_r(-0.005, -0.037, 0.2195), hip_l(-0.005, 0.037, 0.2195);
  const Eigen::Vector3d knee_r(-0.005, -0.037, 0.1265), knee_l(-0.005, 0.037, 0.1265);
  const Eigen::Vector3d ankle_r(-0.005, -0.037, 0.0335), ankle_l(-0.005, 0.037, 0.0335);
  links = {
      link(-1, {0, -0.082, 0.3417}, {0, -1, 0}, 0.025913, {0.0014, -0.0685, 0.3519}),    // 1 shoulderR
      // shoulderL's z as the right side's: §5.3 reads the published 0.012641 as a digit typo
      link(-1, {0, 0.082, 0.3417}, {0, 1, 0}, 0.025913, {0.0014, 0.0685, 0.3519}),       // 2 shoulderL
      link(0, {0, -0.082, 0.3257}, {-1, 0, 0}, 0.168377, {0.0007, -0.1081, 0.3005}),     // 3 armUpperR
      link(1, {0, 0.082, 0.3257}, {-1, 0, 0}, 0.168377, {0.0007, 0.1081, 0.3005}),       // 4 armUpperL
      link(2, {0.016, -0.1244, 0.2833}, {0, -s, s}, 0.0592885, {0.0618, -0.1387, 0.2784}),  // 5 armLowerR
      link(3, {0.016, 0.1244, 0.2833}, {0, s, s}, 0.0592885, {0.0618, 0.1387, 0.2784}),     // 6 armLowerL
      link(-1, hip_r, {0, 0, -1}, 0.0270692, {-0.0045, -0.0370, 0.2379}),   // 7 pelvYR
      link(-1, hip_l, {0, 0, -1}, 0.0270692, {-0.0045, 0.0370, 0.2379}),    // 8 pelvYL
      link(6, hip_r, {-1, 0, 0}, 0.167108, {-0.0232, -0.0371, 0.2056}),     // 9 pelvR
      link(7, hip_l, {-1, 0, 0}, 0.167108, {-0.0232, 0.0371, 0.2056}),      // 10 pelvL
      link(8, hip_r, {0, 1, 0}, 0.119043, {-0.0043, -0.0367, 0.1565}),      // 11 legUpperR
      link(9, hip_l, {0, -1, 0}, 0.119043, {-0.0043, 0.0367, 0.1565}),      // 12 legUpperL
      link(10, knee_r, {0, 1, 0}, 0.0703098, {0.0015, -0.0364, 0.0725}),    // 13 legLowerR
      link(11, knee_l, {0, -1, 0}, 0.0703098, {0.0015, 0.0364, 0.0725}),    // 14 legLowerL
      link(12, ankle_r, {0, -1, 0}, 0.167108, {-0.0235, -0.0368, 0.0474}),  // 15 ankleR
      link(13, ankle_l, {0, 1, 0}, 0.167108, {-0.0235, 0.0368, 0.0474}),    // 16 ankleL
      link(14, ankle_r, {1, 0, 0}, 0.0794462, {-0.0055, -0.0465, 0.0075}),  // 17 footR
      link(15, ankle_l, {1, 0, 0}, 0.0794462, {-0.0055, 0.0465, 0.0075}),   // 18 footL
      link(-1, {0, 0, 0.3927}, {0, 0, 1}, 0.0243577, {-0.0007, 0.0014, 0.3761}),  // 19 neck
      link(18, {0, 0, 0.3927}, {0, -1, 0}, 0.158042, {0.0185, 0.0001, 0.4004}),   // 20 head
  };
}

double BodyMassModel::total_mass() const {
  double m = torso_mass;
  for (const BodyLink& l : links) m += l.mass;
  return m;
}

ServoAngles with_legs(const ServoAngles& upper_body, const std::array<double, 12>& leg_servo_angles) {
  ServoAngles q = upper_body;
  for (std::size_t k = 0; k < leg_servo_angles.size(); ++k) q[6 + k] = leg_servo_angles[k];
  return q;
}

BodyMassPoints body_mass_points(const BodyMassModel& model, const ServoAngles& q) {
  // Each link's displacement from the zero pose, x -> R x + p: its parent's, then its own joint's
  // rotation about the joint's zero-pose anchor.
  std::array<Eigen::Matrix3d, kBodyServos> R;
  std::array<Eigen::Vector3d, kBodyServos> p;
  BodyMassPoints points;
  points[0] = model.torso_com;
  for (int i = 0; i < kBodyServos; ++i) {
    const BodyLink& l = model.links[static_cast<std::size_t>(i)];
    const Eigen::Matrix3d Rj = Eigen::AngleAxisd(q[static_cast<std::size_t>(i)], l.axis).matrix();
    const Eigen::Vector3d pj = l.anchor - Rj * l.anchor;
    if (l.parent < 0) {
      R[i] = Rj, p[i] = pj;
    } else {
      R[i] = R[l.parent] * Rj, p[i] = R[l.parent] * pj + p[l.parent];
    }
    points[static_cast<std::size_t>(i) + 1] = R[i] * l.com + p[i];
  }
  return points;
}

BodyMassPoints body_mass_points(const BodyMassModel& model, const ServoAngles& q, const Eigen::Isometry3d& torso) {
  BodyMassPoints points = body_mass_points(model, q);
  for (Eigen::Vector3d& x : points) x = torso * x;
  return points;
}

Eigen::Vector3d body_com(const BodyMassModel& model, const ServoAngles& q) {
  const BodyMassPoints points = body_mass_points(model, q);
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) moment += body_point_mass(model, i) * points[i];
  return moment / model.total_mass();
}

Eigen::Vector2d multibody_zmp(const BodyMassModel& model, const BodyMassPoints& before, const BodyMassPoints& now,
                              const BodyMassPoints& after, double period, double gravity, double ground_z) {
  Eigen::Vector2d numerator = Eigen::Vector2d::Zero();
  double denominator = 0;
  for (std::size_t i = 0; i < now.size(); ++i) {
    const double m = body_point_mass(model, i);
    const Eigen::Vector3d a = (after[i] - 2 * now[i] + before[i]) / (period * period);
    const double support = m * (a.z() + gravity);
    numerator += support * now[i].head<2>() - m * (now[i].z() - ground_z) * a.head<2>();
    denominator += support;
  }
  // In free fall (or pulled down) nothing presses on the ground: there is no ZMP.
  if (!(denominator > 1e-9 * model.total_mass() * gravity)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return numerator / denominator;
}

}  // namespace darwin::controller
