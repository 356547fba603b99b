#include "start_pose.hpp"

#include <algorithm>
#include <cmath>

#include "darwin/sim/ode/scenario.hpp"

namespace darwin::sim::ode {

Eigen::Isometry3d sole_bottom_pose(const RobotModel& model, const Eigen::Isometry3d& foot_link_pose, int f) {
  const auto& sh = model.links[model.foot_link[f]].shapes[model.sole_shape[f]];
  return foot_link_pose * sh.pose * Eigen::Translation3d(0, 0, -0.5 * sh.box_size.z());
}

double lowest_point(const RobotModel& model, const std::vector<Eigen::Isometry3d>& poses, const Eigen::Vector3d& ground_normal) {
  double lowest = 1e9;
  for (size_t i = 0; i < model.links.size(); ++i)
    for (const auto& sh : model.links[i].shapes) {
      const Eigen::Isometry3d T = poses[i] * sh.pose;
      if (sh.type == CollisionShape::Type::Box) {
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3d corner(((c & 1) ? 0.5 : -0.5) * sh.box_size.x(), ((c & 2) ? 0.5 : -0.5) * sh.box_size.y(),
                                       ((c & 4) ? 0.5 : -0.5) * sh.box_size.z());
          lowest = std::min(lowest, ground_normal.dot(T * corner));
        }
      } else if (sh.type == CollisionShape::Type::Sphere) {
        lowest = std::min(lowest, ground_normal.dot(T.translation()) - sh.radius);
      } else {
        for (int k = 0; k < 32; ++k) {
          const double a = k * M_PI / 16.0;
          for (double z : {-0.5 * sh.length, 0.5 * sh.length})
            lowest = std::min(lowest, ground_normal.dot(T * Eigen::Vector3d(sh.radius * std::cos(a), sh.radius * std::sin(a), z)));
        }
      }
    }
  return lowest;
}

std::vector<double> start_joint_angles(const RobotModel& model, const std::array<int, kServoCount>& counts) {
  std::vector<double> q(model.joints.size(), 0.0);
  for (int s = 0; s < kServoCount; ++s) q[model.servos[s].joint_index] = model.joint_from_servo(s, counts_to_rad(counts[s]));
  return q;
}

std::vector<Eigen::Isometry3d> start_link_poses(const RobotModel& model, const std::array<int, kServoCount>& counts,
                                                const Eigen::Vector3d& ground_normal, double lift_m) {
  const auto q = start_joint_angles(model, counts);
  auto poses = model.forward_kinematics(Eigen::Isometry3d::Identity(), q);
  auto sole = [&](int f) { return sole_bottom_pose(model, poses[model.foot_link[f]], f); };
  const Eigen::Quaterniond qr(sole(0).linear()), ql(sole(1).linear());
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  root.linear() = qr.slerp(0.5, ql).conjugate().toRotationMatrix();
  poses = model.forward_kinematics(root, q);
  const Eigen::Vector3d mid = 0.5 * (sole(0).translation() + sole(1).translation());
  root.translation() -= Eigen::Vector3d(mid.x(), mid.y(), 0.0);
  poses = model.forward_kinematics(root, q);
  root.translation().z() -= lowest_point(model, poses, ground_normal) / ground_normal.z();
  root.translation().z() += lift_m;
  return model.forward_kinematics(root, q);
}

}  // namespace darwin::sim::ode
