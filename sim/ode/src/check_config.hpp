#pragma once
// The contracts of OdePlantConfig, checked by make_ode_plant before anything is built (internal).
#include <string>

#include "darwin/sim/ode/ode_plant.hpp"

namespace darwin::sim::ode {

// Empty if every parameter is in range, else one message naming the first one that is not.
std::string check_config(const OdePlantConfig& config);

}  // namespace darwin::sim::ode
