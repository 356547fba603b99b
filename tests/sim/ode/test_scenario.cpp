#include <gtest/gtest.h>
#include "darwin/sim/ode/scenario.hpp"
using namespace darwin::sim::ode;
TEST(Scenario, Placeholder) { SUCCEED(); }
