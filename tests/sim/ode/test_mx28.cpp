#include <gtest/gtest.h>
#include "darwin/sim/ode/mx28.hpp"
using namespace darwin::sim::ode;
TEST(Mx28, Placeholder) { SUCCEED(); }
