#include "darwin/sim/ode/scenario.hpp"

#include <cmath>

#include "yaml_util.hpp"

namespace darwin::sim::ode {
namespace {

Eigen::Vector3d to_vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

Scenario parse(const YAML::Node& root, const yaml::Reader& r) {
  Scenario s;
  s.source = r.file();
  if (root.IsNull()) return s;  // an empty file is the default scenario
  r.check_keys(root, "", {"name", "end_time", "start_pose", "model", "ground", "extra_trunk_mass", "pushes", "buttons"});
  if (root["name"]) s.name = r.string(root["name"], "name");
  if (root["end_time"]) {
    s.end_time_s = r.number(root["end_time"], "end_time");
    if (!(s.end_time_s > 0.0)) r.fail(root["end_time"], "end_time", "must be > 0");
  }
  if (const YAML::Node sp = root["start_pose"]) {
    r.check_keys(sp, "start_pose", {"counts", "servo_power", "torque_on"});
    if (const YAML::Node c = sp["counts"]) {
      if (!c.IsSequence() || c.size() != kServoCount)
        r.fail(c, "start_pose.counts", "expected a list of 20 servo values (IDs 1..20)");
      for (int i = 0; i < kServoCount; ++i) {
        const std::string path = "start_pose.counts[" + std::to_string(i) + "]";
        const long v = r.integer(c[i], path);
        if (v < 0 || v > 4095) r.fail(c[i], path, "servo value must be 0..4095");
        s.start_counts[i] = static_cast<int>(v);
      }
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
      const double deg = r.number(g["slope_deg"], "ground.slope_deg");
      if (std::abs(deg) >= 45.0) r.fail(g["slope_deg"], "ground.slope_deg", "must be within +-45 degrees");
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
    s.extra_trunk_mass_kg = r.number(r.required(m, "extra_trunk_mass", "mass"), "extra_trunk_mass.mass");
    if (s.extra_trunk_mass_kg < 0.0) r.fail(m["mass"], "extra_trunk_mass.mass", "must be >= 0");
    if (m["position"]) s.extra_trunk_mass_position_m = to_vec(r.vec3(m["position"], "extra_trunk_mass.position"));
  }
  if (const YAML::Node p = root["pushes"]) {
    if (!p.IsSequence()) r.fail(p, "pushes", "expected a list of pushes");
    for (size_t i = 0; i < p.size(); ++i) {
      const std::string path = "pushes[" + std::to_string(i) + "]";
      const YAML::Node n = p[i];
      r.check_keys(n, path, {"time", "duration", "force", "point"});
      Push push;
      push.start_s = r.number(r.required(n, path, "time"), path + ".time");
      push.duration_s = r.number(r.required(n, path, "duration"), path + ".duration");
      if (push.start_s < 0.0) r.fail(n["time"], path + ".time", "must be >= 0");
      if (!(push.duration_s > 0.0)) r.fail(n["duration"], path + ".duration", "must be > 0");
      push.force_world_n = to_vec(r.vec3(r.required(n, path, "force"), path + ".force"));
      if (n["point"]) push.point_trunk_m = to_vec(r.vec3(n["point"], path + ".point"));
      s.pushes.push_back(push);
    }
  }
  if (const YAML::Node b = root["buttons"]) {
    if (!b.IsSequence()) r.fail(b, "buttons", "expected a list of button presses");
    for (size_t i = 0; i < b.size(); ++i) {
      const std::string path = "buttons[" + std::to_string(i) + "]";
      const YAML::Node n = b[i];
      r.check_keys(n, path, {"time", "duration", "button"});
      ButtonPress press;
      press.start_s = r.number(r.required(n, path, "time"), path + ".time");
      if (press.start_s < 0.0) r.fail(n["time"], path + ".time", "must be >= 0");
      if (n["duration"]) {
        press.duration_s = r.number(n["duration"], path + ".duration");
        if (!(press.duration_s > 0.0)) r.fail(n["duration"], path + ".duration", "must be > 0");
      }
      const std::string which = r.string(r.required(n, path, "button"), path + ".button");
      if (which == "mode") press.bits = 1;
      else if (which == "start") press.bits = 2;
      else r.fail(n["button"], path + ".button", "expected 'mode' or 'start', got '" + which + "'");
      s.buttons.push_back(press);
    }
  }
  return s;
}

}  // namespace

std::optional<Scenario> load_scenario(const std::string& path, std::string* error) {
  try {
    yaml::Reader r(path);
    return parse(yaml::load_file(path), r);
  } catch (const yaml::Error& e) {
    if (error) *error = e.what();
  } catch (const YAML::Exception& e) {
    if (error) *error = path + ": " + e.what();
  }
  return std::nullopt;
}

std::optional<Scenario> parse_scenario(const std::string& text, const std::string& source, std::string* error) {
  try {
    yaml::Reader r(source);
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw yaml::Error(source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                        ": YAML syntax error: " + e.msg);
    }
    return parse(root, r);
  } catch (const yaml::Error& e) {
    if (error) *error = e.what();
  } catch (const YAML::Exception& e) {
    if (error) *error = source + ": " + e.what();
  }
  return std::nullopt;
}

}  // namespace darwin::sim::ode
