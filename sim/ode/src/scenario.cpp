#include "darwin/sim/ode/scenario.hpp"

#include <cmath>
#include <sstream>

#include "darwin/hil/yaml_config.hpp"

namespace darwin::sim::ode {
namespace {

namespace yaml = darwin::hil::yaml;
using yaml::Range;

Eigen::Vector3d to_vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

constexpr double kDeg = M_PI / 180.0;

// ZYX, as GroundTruth's roll / pitch / yaw: R = Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Quaterniond from_rpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

const char* const kHoldPoseNames = "upright, upside_down, on_back, on_front, on_left_side, on_right_side";

HoldSegment parse_hold(const YAML::Node& n, const std::string& path, const yaml::Reader& r) {
  r.check_keys(n, path, {"time", "duration", "move", "ramp", "pose", "rpy_deg", "turn", "height"});
  HoldSegment h;
  h.start_s = r.number(r.required(n, path, "time"), path + ".time", Range::at_least(0.0));
  h.duration_s = r.number(r.required(n, path, "duration"), path + ".duration", Range::above(0.0));
  h.move_s = h.duration_s;
  if (n["move"]) {
    h.move_s = r.number(n["move"], path + ".move");
    if (!(h.move_s > 0.0 && h.move_s <= h.duration_s))
      r.fail(n["move"], path + ".move", "must be > 0 and at most the duration (" + yaml::format_number(h.duration_s) + " s), got " + yaml::format_number(h.move_s));
  }
  h.ramp_s = hold_default_ramp_s(h.move_s);
  if (n["ramp"]) {
    h.ramp_s = r.number(n["ramp"], path + ".ramp");
    if (!(h.ramp_s >= 0.0 && h.ramp_s <= 0.5 * h.move_s + 1e-12))
      r.fail(n["ramp"], path + ".ramp", "must be >= 0 and at most half the move (" + yaml::format_number(0.5 * h.move_s) + " s), got " + yaml::format_number(h.ramp_s));
  }
  const int motions = (n["pose"] ? 1 : 0) + (n["rpy_deg"] ? 1 : 0) + (n["turn"] ? 1 : 0);
  if (motions > 1) r.fail(n, path, "pose, rpy_deg and turn exclude each other (one motion per segment)");
  if (const YAML::Node p = n["pose"]) {
    h.pose_name = r.string(p, path + ".pose");
    const auto q = named_hold_pose(h.pose_name);
    if (!q) r.fail(p, path + ".pose", std::string("expected one of ") + kHoldPoseNames + ", got '" + h.pose_name + "'");
    h.motion = HoldSegment::Motion::Pose;
    h.orientation = *q;
  }
  if (const YAML::Node p = n["rpy_deg"]) {
    const auto a = r.vec3(p, path + ".rpy_deg");
    h.motion = HoldSegment::Motion::Pose;
    h.orientation = from_rpy(a[0] * kDeg, a[1] * kDeg, a[2] * kDeg);
    std::ostringstream name;
    name << "rpy_deg [" << a[0] << ", " << a[1] << ", " << a[2] << "]";
    h.pose_name = name.str();
  }
  if (const YAML::Node t = n["turn"]) {
    const std::string tp = path + ".turn";
    r.check_keys(t, tp, {"axis", "angle_deg"});
    h.turn_axis = static_cast<int>(r.choice(r.required(t, tp, "axis"), tp + ".axis", {"x", "y", "z"}));  // the trunk's own axes
    const double deg = r.number(r.required(t, tp, "angle_deg"), tp + ".angle_deg", Range::closed(-3600.0, 3600.0));
    if (deg == 0.0) r.fail(t["angle_deg"], tp + ".angle_deg", "must not be 0 (a turn of zero degrees)");
    h.motion = HoldSegment::Motion::Turn;
    h.turn_rad = deg * kDeg;
  }
  if (const YAML::Node z = n["height"]) h.height_m = r.number(z, path + ".height", Range::above_up_to(0.0, 5.0));  // m
  return h;
}

Scenario parse(const YAML::Node& root, const yaml::Reader& r) {
  Scenario s;
  s.source = r.file();
  if (root.IsNull()) return s;  // an empty file is the default scenario
  r.check_keys(root, "", {"name", "end_time", "start_pose", "model", "ground", "extra_trunk_mass", "pushes", "buttons", "held"});
  if (root["name"]) s.name = r.string(root["name"], "name");
  if (root["end_time"]) {
    s.end_time_s = r.number(root["end_time"], "end_time", Range::above(0.0));
  }
  if (const YAML::Node sp = root["start_pose"]) {
    r.check_keys(sp, "start_pose", {"counts", "servo_power", "torque_on"});
    if (const YAML::Node c = sp["counts"]) {
      r.require_sequence(c, "start_pose.counts", "20 servo values (IDs 1..20)", kServoCount);
      for (int i = 0; i < kServoCount; ++i)
        s.start_counts[i] = static_cast<int>(r.integer(c[i], yaml::Reader::index("start_pose.counts", i), 0, 4095));
    }
    if (sp["servo_power"]) s.servo_power = r.boolean(sp["servo_power"], "start_pose.servo_power");
    if (sp["torque_on"]) s.torque_on = r.boolean(sp["torque_on"], "start_pose.torque_on");
  }
  if (const YAML::Node m = root["model"]) {
    r.check_keys(m, "model", {"torso_com"});
    if (m["torso_com"]) s.torso_com_variant = r.string(m["torso_com"], "model.torso_com");
  }
  if (const YAML::Node g = root["ground"]) {
    r.check_keys(g, "ground", {"slope_deg", "slope_axis"});
    if (g["slope_deg"]) {
      const double deg = r.number(g["slope_deg"], "ground.slope_deg", Range{-45.0, 45.0, true, true});
      s.slope_rad = deg * M_PI / 180.0;
    }
    if (g["slope_axis"]) {
      s.slope_axis = to_vec(r.vec3(g["slope_axis"], "ground.slope_axis"));
      if (s.slope_axis.norm() < 1e-9) r.fail(g["slope_axis"], "ground.slope_axis", "must not be zero");
      s.slope_axis.normalize();
    }
  }
  if (const YAML::Node m = root["extra_trunk_mass"]) {
    r.check_keys(m, "extra_trunk_mass", {"mass", "position"});
    s.extra_trunk_mass_kg = r.number(r.required(m, "extra_trunk_mass", "mass"), "extra_trunk_mass.mass", Range::at_least(0.0));
    if (m["position"]) s.extra_trunk_mass_position_m = to_vec(r.vec3(m["position"], "extra_trunk_mass.position"));
  }
  if (const YAML::Node p = root["pushes"]) {
    r.require_sequence(p, "pushes", "pushes {time, duration, force, [point]}");
    for (size_t i = 0; i < p.size(); ++i) {
      const std::string path = "pushes[" + std::to_string(i) + "]";
      const YAML::Node n = p[i];
      r.check_keys(n, path, {"time", "duration", "force", "point"});
      Push push;
      push.start_s = r.number(r.required(n, path, "time"), path + ".time", Range::at_least(0.0));
      push.duration_s = r.number(r.required(n, path, "duration"), path + ".duration", Range::above(0.0));
      push.force_world_n = to_vec(r.vec3(r.required(n, path, "force"), path + ".force"));
      if (n["point"]) push.point_trunk_m = to_vec(r.vec3(n["point"], path + ".point"));
      s.pushes.push_back(push);
    }
  }
  if (const YAML::Node b = root["buttons"]) {
    r.require_sequence(b, "buttons", "button presses {time, [duration], button}");
    for (size_t i = 0; i < b.size(); ++i) {
      const std::string path = "buttons[" + std::to_string(i) + "]";
      const YAML::Node n = b[i];
      r.check_keys(n, path, {"time", "duration", "button"});
      ButtonPress press;
      press.start_s = r.number(r.required(n, path, "time"), path + ".time", Range::at_least(0.0));
      if (n["duration"]) press.duration_s = r.number(n["duration"], path + ".duration", Range::above(0.0));
      // BUTTON bit 0 = mode, bit 1 = start.
      press.bits = r.choice(r.required(n, path, "button"), path + ".button", {"mode", "start"}) == 0 ? 1 : 2;
      s.buttons.push_back(press);
    }
  }
  if (const YAML::Node h = root["held"]) {
    r.require_sequence(h, "held", "segments {time, duration, [move], [ramp], [pose | rpy_deg | turn], [height]}");
    for (size_t i = 0; i < h.size(); ++i) {
      const std::string path = "held[" + std::to_string(i) + "]";
      HoldSegment seg = parse_hold(h[i], path, r);
      if (!s.held.empty()) {
        const HoldSegment& prev = s.held.back();
        const double prev_end = prev.start_s + prev.duration_s;
        if (seg.start_s < prev_end - 1e-9) {
          std::ostringstream m;
          m << "starts at " << seg.start_s << " s, before held[" << i - 1 << "] ends (" << prev_end
            << " s): segments are in time order and do not overlap";
          r.fail(h[i]["time"], path + ".time", m.str());
        }
      }
      s.held.push_back(seg);
    }
  }
  return s;
}

}  // namespace

std::optional<Eigen::Quaterniond> named_hold_pose(const std::string& name) {
  if (name == "upright") return from_rpy(0, 0, 0);
  if (name == "upside_down") return from_rpy(M_PI, 0, 0);
  if (name == "on_back") return from_rpy(0, -M_PI / 2, 0);       // trunk x (front) up
  if (name == "on_front") return from_rpy(0, M_PI / 2, 0);       // trunk x down
  if (name == "on_left_side") return from_rpy(-M_PI / 2, 0, 0);  // trunk y (left) down
  if (name == "on_right_side") return from_rpy(M_PI / 2, 0, 0);  // trunk y up
  return std::nullopt;
}

std::optional<Scenario> parse_scenario(const std::string& text, const std::string& source, std::string* error) {
  const yaml::Reader r(source);
  try {
    return parse(yaml::parse(text, source), r);
  } catch (const yaml::Error& e) {
    if (error) *error = e.what();
  } catch (const YAML::Exception& e) {
    if (error) *error = r.convert(e).what();
  }
  return std::nullopt;
}

std::optional<Scenario> load_scenario(const std::string& path, std::string* error) {
  std::string text;
  try {
    text = yaml::read_file(path);
  } catch (const yaml::Error& e) {
    if (error) *error = e.what();
    return std::nullopt;
  }
  return parse_scenario(text, path, error);
}

}  // namespace darwin::sim::ode
