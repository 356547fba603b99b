// libFuzzer target for the robot-model loader (sim/ode load_robot_model): any text as the URDF, with
// the shipped servo map (assets/darwin-op-servos.yaml), either loads or comes back as nullopt with its
// one error message; an exception leaving the loader, a crash or a sanitizer report is a finding. The
// loader reads paths only, so the text goes to an in-memory file (fuzz_support.hpp: MemFile). A model
// that loads keeps the promises of model.hpp (parents before children, unit joint axes, positive
// finite masses and inertias, finite frames, collision shapes of positive size (ODE aborts on
// negative ones), every servo, foot, sole and IMU frame resolved), and its kinematics and centre of
// mass can be computed.
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "darwin/sim/ode/model.hpp"
#include "fuzz_support.hpp"

#ifndef DARWIN_FUZZ_ASSETS_DIR
#error "DARWIN_FUZZ_ASSETS_DIR must name the assets folder"
#endif

using darwin::sim::ode::CollisionShape;
using darwin::sim::ode::RobotModel;

// urdfdom 3.0.1 (Debian 12) leaks the links of a URDF whose joints form a loop when it refuses it
// ("no unique root": its links hold each other by shared_ptr). Not this project's code, and harmless
// where it happens (darwin-sim exits on a model it cannot load); tests/fuzz/README.md, findings.
extern "C" const char* __lsan_default_suppressions() { return "leak:liburdfdom_model.so\n"; }

namespace {

void check_model(const RobotModel& m) {
  DARWIN_FUZZ_CHECK(!m.links.empty() && m.links[0].parent_joint == -1);
  for (std::size_t i = 0; i < m.joints.size(); ++i) {
    const auto& j = m.joints[i];
    DARWIN_FUZZ_CHECK(j.parent_link >= 0 && j.child_link > j.parent_link);
    DARWIN_FUZZ_CHECK(j.child_link < static_cast<int>(m.links.size()));
    DARWIN_FUZZ_CHECK(m.links[j.child_link].parent_joint == static_cast<int>(i));
    DARWIN_FUZZ_CHECK(std::abs(j.axis.norm() - 1.0) < 1e-9);
  }
  for (const auto& j : m.joints) DARWIN_FUZZ_CHECK(j.origin.matrix().allFinite());
  for (const auto& l : m.links) {
    DARWIN_FUZZ_CHECK(l.mass > 0.0 && std::isfinite(l.mass) && l.com.allFinite() && l.inertia.allFinite());
    for (const auto& s : l.shapes) {
      DARWIN_FUZZ_CHECK(s.pose.matrix().allFinite());
      if (s.type == CollisionShape::Type::Box) DARWIN_FUZZ_CHECK((s.box_size.array() > 0.0).all() && s.box_size.allFinite());
      else DARWIN_FUZZ_CHECK(s.radius > 0.0 && std::isfinite(s.radius));
      if (s.type == CollisionShape::Type::Cylinder) DARWIN_FUZZ_CHECK(s.length > 0.0 && std::isfinite(s.length));
    }
  }
  for (const auto& f : m.frames) {
    DARWIN_FUZZ_CHECK(f.link >= 0 && f.link < static_cast<int>(m.links.size()));
    DARWIN_FUZZ_CHECK(f.pose.matrix().allFinite());
  }
  for (const auto& s : m.servos) {
    DARWIN_FUZZ_CHECK(s.joint_index >= 0 && s.joint_index < static_cast<int>(m.joints.size()));
    DARWIN_FUZZ_CHECK(s.sign == 1.0 || s.sign == -1.0);
  }
  DARWIN_FUZZ_CHECK(m.trunk_link >= 0 && m.trunk_link < static_cast<int>(m.links.size()));
  for (int f = 0; f < 2; ++f) {
    DARWIN_FUZZ_CHECK(m.foot_link[f] >= 0 && m.foot_link[f] < static_cast<int>(m.links.size()));
    const auto& shapes = m.links[m.foot_link[f]].shapes;
    DARWIN_FUZZ_CHECK(m.sole_shape[f] >= 0 && m.sole_shape[f] < static_cast<int>(shapes.size()));
    DARWIN_FUZZ_CHECK(shapes[m.sole_shape[f]].type == CollisionShape::Type::Box);
  }
  for (const int fr : {m.accelerometer_frame, m.gyro_frame}) {
    DARWIN_FUZZ_CHECK(fr >= 0 && fr < static_cast<int>(m.frames.size()));
    DARWIN_FUZZ_CHECK(m.frames[fr].link == m.trunk_link);
  }
  const std::vector<double> q(m.joints.size(), 0.1);
  const auto poses = m.forward_kinematics(Eigen::Isometry3d::Identity(), q);
  DARWIN_FUZZ_CHECK(poses.size() == m.links.size());
  (void)m.center_of_mass(poses);
  for (int s = 0; s < darwin::sim::kServoCount; ++s) (void)m.servo_from_joint(s, m.joint_from_servo(s, 0.3));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static darwin::fuzz::MemFile file("fuzz.urdf");
  static const std::string servo_map = std::string(DARWIN_FUZZ_ASSETS_DIR) + "/darwin-op-servos.yaml";
  const std::string& path = file.write(data, size);
  std::string error;
  try {
    const auto model = darwin::sim::ode::load_robot_model(path, servo_map, &error);
    if (model) {
      check_model(*model);
    } else {
      DARWIN_FUZZ_CHECK(!error.empty());
    }
  } catch (const std::exception& e) {
    darwin::fuzz::escaped(e.what());
  }
  return 0;
}
