#include "darwin/sim/ode/model.hpp"

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>

#include "darwin/hil/yaml_config.hpp"

#ifndef DARWIN_SIM_ODE_ASSETS_DIR
#define DARWIN_SIM_ODE_ASSETS_DIR "assets"
#endif

namespace darwin::sim::ode {
namespace {

namespace yaml = darwin::hil::yaml;

// Collects urdfdom's console messages so that a parse failure can say why. urdfdom also reports some
// errors and carries on without the element (a collision whose numbers do not parse is left out):
// `errors` says it did.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors = true;
  }
  std::string messages;
  bool errors = false;
};

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return t;
}

struct Lumped {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

// Adds (m, c, I about c) to `acc`, all in the same frame.
void combine(Lumped& acc, double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I) {
  if (m <= 0.0) return;
  const double M = acc.mass + m;
  const Eigen::Vector3d C = (acc.mass * acc.com + m * c) / M;
  auto shift = [](double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  acc.inertia = acc.inertia + shift(acc.mass, acc.com - C) + I + shift(m, c - C);
  acc.mass = M;
  acc.com = C;
}

bool fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// The offset of the first byte that keeps `text` from being UTF-8 text without NUL (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF), or npos. TinyXML 2.6.2, which urdfdom parses
// with, steps over a multi-byte character by its lead byte's length without looking at the bytes it
// skips: a lead byte near the end of the text (or before a NUL) made it step past the string's
// terminator and read the heap beyond it (ASan: heap-buffer-overflow in TiXmlBase::ReadName; found
// with fuzz_urdf). XML allows neither NUL nor malformed UTF-8, so such a file is refused before
// TinyXML sees it.
std::size_t first_non_utf8(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    if (c == 0) return i;
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (n - i < len) return i;
    if (b[i + 1] < lo || b[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if (b[i + k] < 0x80 || b[i + k] > 0xBF) return i;
    i += len;
  }
  return std::string::npos;
}

}  // namespace

int RobotModel::link_index(const std::string& name) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::joint_index(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::frame_index(const std::string& name) const {
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name == name) return static_cast<int>(i);
  return -1;
}

double RobotModel::total_mass() const {
  double m = 0.0;
  for (const auto& l : links) m += l.mass;
  return m;
}

std::vector<Eigen::Isometry3d> RobotModel::forward_kinematics(const Eigen::Isometry3d& root_pose,
                                                              const std::vector<double>& q) const {
  std::vector<Eigen::Isometry3d> poses(links.size(), root_pose);
  for (size_t j = 0; j < joints.size(); ++j) {
    const auto& jm = joints[j];
    const double angle = j < q.size() ? q[j] : 0.0;
    poses[jm.child_link] =
        poses[jm.parent_link] * jm.origin * Eigen::Isometry3d(Eigen::AngleAxisd(angle, jm.axis));
  }
  return poses;
}

Eigen::Vector3d RobotModel::center_of_mass(const std::vector<Eigen::Isometry3d>& poses) const {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0.0;
  for (size_t i = 0; i < links.size(); ++i) {
    c += links[i].mass * (poses[i] * links[i].com);
    m += links[i].mass;
  }
  return m > 0.0 ? Eigen::Vector3d(c / m) : c;
}

double RobotModel::joint_from_servo(int s, double servo_angle) const {
  return servos[s].sign * (servo_angle - servos[s].offset_rad);
}

double RobotModel::servo_from_joint(int s, double joint_angle) const {
  return joint_angle / servos[s].sign + servos[s].offset_rad;
}

std::optional<RobotModel> load_robot_model(const std::string& urdf_path, const std::string& servo_map_path,
                                           std::string* error) {
  std::ifstream in(urdf_path);
  if (!in) {
    fail(error, urdf_path + ": cannot open URDF file");
    return std::nullopt;
  }
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  if (const std::size_t bad = first_non_utf8(xml); bad != std::string::npos) {
    const std::size_t line = 1 + static_cast<std::size_t>(std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(bad), '\n'));
    fail(error, urdf_path + ":" + std::to_string(line) + ": not UTF-8 text (byte " + std::to_string(bad) +
                    (xml[bad] == '\0' ? " is NUL" : " starts a malformed or truncated character") + ")");
    return std::nullopt;
  }

  CaptureHandler capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  if (!urdf_model) {
    fail(error, urdf_path + ": urdfdom could not parse the file: " + capture.messages);
    return std::nullopt;
  }
  if (capture.errors) {  // parsed, but without what it could not read
    fail(error, urdf_path + ": urdfdom could not read all of the file: " + capture.messages);
    return std::nullopt;
  }

  // urdfdom builds its tree from the joints without checking that a link has one parent: a link that
  // is the child of two joints can close a loop, and the walk below would never end (fuzz_urdf).
  {
    std::map<std::string, std::string> parent_joint_of;
    for (const auto& [name, joint] : urdf_model->joints_) {
      if (!joint) continue;
      const auto [it, inserted] = parent_joint_of.emplace(joint->child_link_name, name);
      if (!inserted) {
        fail(error, urdf_path + ": link '" + joint->child_link_name + "' is the child of two joints ('" + it->second +
                        "' and '" + name + "'): a URDF must be a tree");
        // Its links may now own each other (child_links are shared pointers): let them go.
        for (auto& [link_name, link] : urdf_model->links_)
          if (link) link->child_links.clear(), link->child_joints.clear();
        return std::nullopt;
      }
    }
  }

  RobotModel model;
  // Walk the tree breadth-first. Each URDF link either becomes a model link (root, or child of a
  // movable joint) or is folded into the model link it is fixed to.
  struct Item {
    urdf::LinkConstSharedPtr link;
    int owner;                      // model link it belongs to
    Eigen::Isometry3d in_owner;     // its frame in the owner's frame
  };
  std::map<int, Lumped> lumped;
  std::deque<Item> queue;
  queue.push_back({urdf_model->getRoot(), -1, Eigen::Isometry3d::Identity()});
  std::size_t visited = 0;
  while (!queue.empty()) {
    if (++visited > urdf_model->links_.size()) {  // every link once: anything else is not a tree
      fail(error, urdf_path + ": its links do not form a tree (a link is reached twice)");
      return std::nullopt;
    }
    Item it = queue.front();
    queue.pop_front();
    int owner = it.owner;
    Eigen::Isometry3d in_owner = it.in_owner;
    const auto& ul = it.link;
    const auto& pj = ul->parent_joint;
    const bool movable = !pj || (pj->type == urdf::Joint::REVOLUTE || pj->type == urdf::Joint::CONTINUOUS);
    if (pj && !movable && pj->type != urdf::Joint::FIXED) {
      fail(error, urdf_path + ": joint '" + pj->name + "' has an unsupported type (only revolute, continuous, fixed)");
      return std::nullopt;
    }
    if (movable) {
      LinkModel lm;
      lm.name = ul->name;
      const int index = static_cast<int>(model.links.size());
      if (pj) {
        JointModel jm;
        jm.name = pj->name;
        jm.parent_link = owner;
        jm.child_link = index;
        jm.origin = in_owner * to_iso(pj->parent_to_joint_origin_transform);
        if (!jm.origin.matrix().allFinite()) {
          fail(error, urdf_path + ": joint '" + pj->name + "' has an origin that is not finite");
          return std::nullopt;
        }
        jm.axis = Eigen::Vector3d(pj->axis.x, pj->axis.y, pj->axis.z);
        if (jm.axis.norm() < 1e-9) {
          fail(error, urdf_path + ": joint '" + pj->name + "' has a zero axis");
          return std::nullopt;
        }
        jm.axis.normalize();
        if (pj->type == urdf::Joint::REVOLUTE && pj->limits) {
          jm.lower = pj->limits->lower;
          jm.upper = pj->limits->upper;
          jm.effort = pj->limits->effort;
          jm.velocity = pj->limits->velocity;
        } else {
          jm.lower = -M_PI;
          jm.upper = M_PI;
        }
        lm.parent_joint = static_cast<int>(model.joints.size());
        model.joints.push_back(jm);
      }
      model.links.push_back(lm);
      owner = index;
      in_owner = Eigen::Isometry3d::Identity();
    } else {
      const Eigen::Isometry3d frame = in_owner * to_iso(pj->parent_to_joint_origin_transform);
      if (!frame.matrix().allFinite()) {
        fail(error, urdf_path + ": joint '" + pj->name + "' has an origin that is not finite");
        return std::nullopt;
      }
      in_owner = frame;
      model.frames.push_back({ul->name, owner, frame});
    }
    // Mass and collision shapes go to the owner, expressed in its frame.
    if (ul->inertial && ul->inertial->mass > 0.0) {
      const Eigen::Isometry3d ip = in_owner * to_iso(ul->inertial->origin);
      const auto& i = *ul->inertial;
      Eigen::Matrix3d I;
      I << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
      if (!std::isfinite(i.mass) || !ip.matrix().allFinite() || !I.allFinite()) {
        fail(error, urdf_path + ": link '" + ul->name + "' has an <inertial> that is not finite (mass, origin or inertia)");
        return std::nullopt;
      }
      combine(lumped[owner], i.mass, ip.translation(), ip.linear() * I * ip.linear().transpose());
    }
    for (const auto& c : ul->collision_array) {
      if (!c || !c->geometry) continue;
      CollisionShape s;
      s.name = c->name;
      s.pose = in_owner * to_iso(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c->geometry);
          s.type = CollisionShape::Type::Box;
          s.box_size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::SPHERE:
          s.type = CollisionShape::Type::Sphere;
          s.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
          break;
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
          s.type = CollisionShape::Type::Cylinder;
          s.radius = cy.radius;
          s.length = cy.length;
          break;
        }
        default:
          fail(error, urdf_path + ": link '" + ul->name + "': only box, sphere and cylinder collisions are supported");
          return std::nullopt;
      }
      // ODE refuses (aborts on) negative sizes; a collision of size zero or not finite is a mistake.
      const bool sized = s.type == CollisionShape::Type::Box      ? (s.box_size.array() > 0.0).all() && s.box_size.allFinite()
                         : s.type == CollisionShape::Type::Sphere ? s.radius > 0.0 && std::isfinite(s.radius)
                                                                   : s.radius > 0.0 && std::isfinite(s.radius) && s.length > 0.0 &&
                                                                         std::isfinite(s.length);
      if (!sized || !s.pose.matrix().allFinite()) {
        fail(error, urdf_path + ": link '" + ul->name + "': collision '" + s.name + "' needs finite, positive sizes and a finite origin");
        return std::nullopt;
      }
      model.links[owner].shapes.push_back(s);
    }
    for (const auto& cj : ul->child_joints) {
      auto child = urdf_model->getLink(cj->child_link_name);
      queue.push_back({child, owner, in_owner});
    }
  }
  for (size_t i = 0; i < model.links.size(); ++i) {
    const auto& l = lumped[static_cast<int>(i)];
    if (l.mass <= 0.0) {
      fail(error, urdf_path + ": link '" + model.links[i].name + "' has no mass (every moving link needs <inertial>)");
      return std::nullopt;
    }
    if (!std::isfinite(l.mass) || !l.com.allFinite() || !l.inertia.allFinite()) {
      fail(error, urdf_path + ": link '" + model.links[i].name + "' has a mass, centre of mass or inertia that is not finite");
      return std::nullopt;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(l.inertia);
    if (es.eigenvalues().minCoeff() <= 0.0) {
      fail(error, urdf_path + ": link '" + model.links[i].name + "' has an inertia tensor that is not positive definite");
      return std::nullopt;
    }
    model.links[i].mass = l.mass;
    model.links[i].com = l.com;
    model.links[i].inertia = l.inertia;
  }

  // Servo map.
  try {
    const yaml::Reader r(servo_map_path);
    const YAML::Node root = yaml::load_file(servo_map_path);
    r.check_keys(root, "", {"servos", "trunk_link", "feet", "imu"});
    const YAML::Node servos = r.required(root, "", "servos");
    r.require_sequence(servos, "servos", std::to_string(kServoCount) + " servos", kServoCount);
    std::array<bool, kServoCount> seen{};
    for (size_t k = 0; k < servos.size(); ++k) {
      const std::string path = "servos[" + std::to_string(k) + "]";
      const YAML::Node s = servos[k];
      r.check_keys(s, path, {"id", "name", "joint", "sign", "offset_rad"});
      const long long id = r.integer(r.required(s, path, "id"), path + ".id", 1, kServoCount);
      if (seen[id - 1]) r.fail(s["id"], path + ".id", "duplicate servo ID");
      seen[id - 1] = true;
      ServoMapEntry e;
      e.id = static_cast<int>(id);
      e.name = s["name"] ? r.string(s["name"], path + ".name") : std::string();
      e.joint = r.string(r.required(s, path, "joint"), path + ".joint");
      e.joint_index = model.joint_index(e.joint);
      if (e.joint_index < 0) r.fail(s["joint"], path + ".joint", "no revolute joint '" + e.joint + "' in " + urdf_path);
      e.sign = s["sign"] ? r.number(s["sign"], path + ".sign") : 1.0;
      if (e.sign != 1.0 && e.sign != -1.0) r.fail(s["sign"], path + ".sign", "sign must be 1 or -1");
      e.offset_rad = s["offset_rad"] ? r.number(s["offset_rad"], path + ".offset_rad") : 0.0;
      model.servos[id - 1] = e;
    }
    const YAML::Node trunk = r.required(root, "", "trunk_link");
    model.trunk_link = model.link_index(r.string(trunk, "trunk_link"));
    if (model.trunk_link < 0) r.fail(trunk, "trunk_link", "no such link in " + urdf_path);
    const YAML::Node feet = r.required(root, "", "feet");
    r.check_keys(feet, "feet", {"right", "left"});
    for (int f = 0; f < 2; ++f) {
      const std::string side = f == 0 ? "right" : "left";
      const std::string path = "feet." + side;
      const YAML::Node n = r.required(feet, "feet", side);
      r.check_keys(n, path, {"link", "sole_collision"});
      const int link = model.link_index(r.string(r.required(n, path, "link"), path + ".link"));
      if (link < 0) r.fail(n["link"], path + ".link", "no such link in " + urdf_path);
      const std::string sole = r.string(r.required(n, path, "sole_collision"), path + ".sole_collision");
      int shape = -1;
      for (size_t i = 0; i < model.links[link].shapes.size(); ++i)
        if (model.links[link].shapes[i].name == sole && model.links[link].shapes[i].type == CollisionShape::Type::Box)
          shape = static_cast<int>(i);
      if (shape < 0) r.fail(n["sole_collision"], path + ".sole_collision", "no box collision '" + sole + "' on that link");
      model.foot_link[f] = link;
      model.sole_shape[f] = shape;
    }
    const YAML::Node imu = r.required(root, "", "imu");
    r.check_keys(imu, "imu", {"accelerometer_link", "gyro_link"});
    model.accelerometer_frame = model.frame_index(r.string(r.required(imu, "imu", "accelerometer_link"), "imu.accelerometer_link"));
    if (model.accelerometer_frame < 0) r.fail(imu["accelerometer_link"], "imu.accelerometer_link", "no fixed frame of that name in " + urdf_path);
    model.gyro_frame = model.frame_index(r.string(r.required(imu, "imu", "gyro_link"), "imu.gyro_link"));
    if (model.gyro_frame < 0) r.fail(imu["gyro_link"], "imu.gyro_link", "no fixed frame of that name in " + urdf_path);
    if (model.frames[model.accelerometer_frame].link != model.trunk_link || model.frames[model.gyro_frame].link != model.trunk_link)
      r.fail(imu, "imu", "the IMU frames must be fixed to the trunk link");
  } catch (const yaml::Error& e) {
    fail(error, e.what());
    return std::nullopt;
  } catch (const YAML::Exception& e) {
    fail(error, yaml::Reader(servo_map_path).convert(e).what());
    return std::nullopt;
  }
  return model;
}

bool apply_torso_com_variant(RobotModel& model, const std::string& path, const std::string& variant,
                             std::string* error) {
  try {
    yaml::Reader r(path);
    const YAML::Node root = yaml::load_file(path);
    r.require_map(root, "");
    const YAML::Node table = r.required(root, "", "torso_com");
    r.require_map(table, "torso_com");
    const YAML::Node v = table[variant];
    if (!v.IsDefined()) {
      std::string names;
      for (const auto& kv : table) names += (names.empty() ? "" : ", ") + kv.first.as<std::string>();
      r.fail(table, "torso_com", "no variant '" + variant + "' (known: " + names + ")");
    }
    const auto c = r.vec3(v, "torso_com." + variant);
    model.links[model.trunk_link].com = Eigen::Vector3d(c[0], c[1], c[2]);
    return true;
  } catch (const yaml::Error& e) {
    return fail(error, e.what());
  } catch (const YAML::Exception& e) {
    return fail(error, yaml::Reader(path).convert(e).what());
  }
}

void add_point_mass(RobotModel& model, int link, double mass, const Eigen::Vector3d& p) {
  Lumped acc{model.links[link].mass, model.links[link].com, model.links[link].inertia};
  combine(acc, mass, p, Eigen::Matrix3d::Zero());
  model.links[link].mass = acc.mass;
  model.links[link].com = acc.com;
  model.links[link].inertia = acc.inertia;
}

std::string default_assets_dir() {
  if (const char* env = std::getenv("DARWIN_ASSETS_DIR"); env && *env) return env;
  return DARWIN_SIM_ODE_ASSETS_DIR;
}

}  // namespace darwin::sim::ode
