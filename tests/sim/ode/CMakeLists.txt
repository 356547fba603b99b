add_executable(test_sim_ode
  test_model.cpp
  test_mx28.cpp
  test_scenario.cpp
  test_plant.cpp)
target_link_libraries(test_sim_ode PRIVATE darwin_sim_ode GTest::gtest_main)
target_compile_definitions(test_sim_ode PRIVATE DARWIN_TEST_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
gtest_discover_tests(test_sim_ode DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

add_executable(bench_sim_ode bench_sim_ode.cpp)
target_link_libraries(bench_sim_ode PRIVATE darwin_sim_ode benchmark::benchmark)
