add_executable(test_sim_ode
  test_model.cpp
  test_mx28.cpp
  test_scenario.cpp
  test_imu_model.cpp
  test_fsr_model.cpp
  test_scenario_events.cpp
  test_plant.cpp)
target_link_libraries(test_sim_ode PRIVATE darwin_sim_ode GTest::gtest_main)
# test_scenario_events tests an internal unit of the library (sim/ode/src/scenario_events.hpp).
target_include_directories(test_sim_ode PRIVATE ${PROJECT_SOURCE_DIR}/sim/ode/src)
target_compile_definitions(test_sim_ode PRIVATE DARWIN_TEST_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
gtest_discover_tests(test_sim_ode DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

add_executable(bench_sim_ode bench_sim_ode.cpp)
target_link_libraries(bench_sim_ode PRIVATE darwin_sim_ode benchmark::benchmark)
