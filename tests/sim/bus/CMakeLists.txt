# Unit tests of the pure bus engine (no pty, no wall clock): golden bytes for every instruction and
# edge case of the CM730 / MX-28 / FSR firmware emulation.
add_executable(test_sim_bus
  cm730_test.cpp
  mx28_test.cpp
  bus_test.cpp
  faults_test.cpp)
target_link_libraries(test_sim_bus PRIVATE darwin_sim_bus GTest::gtest_main)
gtest_discover_tests(test_sim_bus DISCOVERY_MODE PRE_TEST)
