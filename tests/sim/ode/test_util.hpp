#pragma once
#include <string>

#include "darwin/sim/ode/ode_plant.hpp"

namespace darwin::sim::ode::test {

inline std::string asset(const std::string& rel) { return std::string(DARWIN_TEST_ASSETS_DIR) + "/" + rel; }

inline OdePlantConfig quiet_config() {
  OdePlantConfig c;
  c.urdf_path = asset("darwin-op.urdf");
  c.servo_map_path = asset("darwin-op-servos.yaml");
  c.variants_path = asset("darwin-op-variants.yaml");
  return c;
}

inline OdePlantConfig scenario_config(const std::string& scenario_file) {
  OdePlantConfig c = quiet_config();
  c.scenario_path = asset("scenarios/" + scenario_file);
  return c;
}

}  // namespace darwin::sim::ode::test
