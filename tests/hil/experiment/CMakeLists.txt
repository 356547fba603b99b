# Tests of hil/experiment: bisection, phase finding, the COM jerk metric and the run cache on synthetic
# data; and the push benchmark end to end (darwin-walk on darwin-sim) on one cell, twice, to show the
# cache resumes a sweep.
add_executable(test_experiment test_experiment.cpp)
target_link_libraries(test_experiment PRIVATE darwin_experiment GTest::gtest_main)
if(TARGET darwin-walk AND TARGET darwin-sim)
  target_compile_definitions(test_experiment PRIVATE
    DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>"
    DARWIN_WALK_EXE="$<TARGET_FILE:darwin-walk>"
    DARWIN_EXPERIMENT_EXE="$<TARGET_FILE:darwin-experiment>"
    DARWIN_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
  add_dependencies(test_experiment darwin-walk darwin-sim darwin-experiment)
endif()
gtest_discover_tests(test_experiment DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)

# The tool's own quick check of the chain (exit 0 only if its one cell was measured).
if(TARGET darwin-walk AND TARGET darwin-sim)
  add_test(NAME darwin_experiment_push_smoke
           COMMAND darwin-experiment push --smoke --no-cache --out ${CMAKE_CURRENT_BINARY_DIR}/push-smoke)
  set_tests_properties(darwin_experiment_push_smoke PROPERTIES TIMEOUT 120)
endif()
