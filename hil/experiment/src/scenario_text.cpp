#include "darwin/experiment/scenario_text.hpp"

#include <yaml-cpp/yaml.h>

namespace darwin::experiment {

std::string load_base_scenario(const std::filesystem::path& path, std::string& error) {
  try {
    YAML::Node base = YAML::LoadFile(path.string());
    if (!base.IsMap()) {
      error = path.string() + ": a scenario is a YAML map";
      return {};
    }
    base.remove("pushes");
    YAML::Emitter e;
    e << base;
    return e.c_str();
  } catch (const YAML::Exception& ex) {
    error = path.string() + ": " + ex.what();
    return {};
  }
}

std::string scenario_with_pushes(const std::string& base, const std::vector<ScenarioPush>& pushes) {
  YAML::Node root = YAML::Load(base);
  root.remove("end_time");  // darwin-sim serves until the controller is done
  if (!pushes.empty()) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& push : pushes) {
      YAML::Node p;
      p["time"] = push.time_s;
      p["duration"] = push.duration_s;
      for (double f : push.force_n) p["force"].push_back(f);
      for (double x : push.point_m) p["point"].push_back(x);
      p["force"].SetStyle(YAML::EmitterStyle::Flow);
      p["point"].SetStyle(YAML::EmitterStyle::Flow);
      list.push_back(p);
    }
    root["pushes"] = list;
  }
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::array<double, 3> push_direction(const std::string& d) {
  if (d == "+y") return {0, 1, 0};
  if (d == "-y") return {0, -1, 0};
  if (d == "+x") return {1, 0, 0};
  if (d == "-x") return {-1, 0, 0};
  return {0, 0, 0};
}

}  // namespace darwin::experiment
