# Tests of controller/core (the pattern generator). The benchmark is built but not registered.
if(TARGET darwin_controller_core)
  add_executable(test_controller_core
    test_dare.cpp
    test_preview_control.cpp
    test_lipm.cpp
    test_capture_point.cpp
    test_step_adjuster.cpp
    test_leg_kinematics.cpp
    test_footstep_planner.cpp
    test_zmp_swing.cpp
    test_pattern_generator.cpp
    test_contracts.cpp
    test_no_alloc.cpp
    test_compliance_balance.cpp
    test_landing.cpp
    test_fuzzy_supervisor.cpp
    test_state_estimator.cpp
    test_body_mass.cpp
  )
  target_link_libraries(test_controller_core PRIVATE darwin_controller_core GTest::gtest_main)
  gtest_discover_tests(test_controller_core)

  add_executable(bench_controller_core bench_controller_core.cpp)
  target_link_libraries(bench_controller_core PRIVATE darwin_controller_core benchmark::benchmark)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop/CMakeLists.txt)
  add_subdirectory(closed_loop)
endif()

# One darwin-walk tick including the bus traffic encode/decode (in-memory link); not a ctest test.
if(TARGET darwin_controller_io)
  add_executable(bench_controller_tick bench_controller_tick.cpp)
  target_link_libraries(bench_controller_tick PRIVATE darwin_controller_core darwin_controller_io benchmark::benchmark)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt AND TARGET darwin-walk)
  add_subdirectory(app)
endif()

# controller/deploy: the static i686 build, its emulated walk and darwin-deploy (needs darwin-sim).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/deploy/CMakeLists.txt AND TARGET darwin-sim AND TARGET darwin-walk)
  add_subdirectory(deploy)
endif()

# Smoke runs of the benchmarks (a few iterations, no timing asserted): they must still run. A
# benchmark that skips with an error prints "ERROR OCCURRED" and exits 0, so that text fails them.
foreach(bench bench_controller_core bench_controller_tick)
  if(TARGET ${bench})
    add_test(NAME ${bench}_smoke COMMAND ${bench} --benchmark_min_time=0.001 --benchmark_repetitions=1)
    set_tests_properties(${bench}_smoke PROPERTIES FAIL_REGULAR_EXPRESSION "ERROR OCCURRED" TIMEOUT 120 LABELS bench)
  endif()
endforeach()
