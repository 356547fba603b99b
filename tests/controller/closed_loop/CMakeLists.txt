# Closed-loop tests: the real darwin-walk against the real darwin-sim (ODE plant, lockstep) over a pty,
# judged from the simulator's ground-truth log; plus darwin-walk's refusals on bad input.
if(TARGET darwin-walk AND TARGET darwin-sim AND TARGET dxl)
  add_executable(test_closed_loop closed_loop_test.cpp landing_test.cpp buttons_test.cpp fault_matrix_test.cpp recovery_steps_test.cpp)
  target_include_directories(test_closed_loop PRIVATE ${CMAKE_SOURCE_DIR}/tests/sim/app)
  target_link_libraries(test_closed_loop PRIVATE darwin_experiment darwin_protocols GTest::gtest_main)
  target_compile_definitions(test_closed_loop PRIVATE
    DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>"
    DARWIN_WALK_EXE="$<TARGET_FILE:darwin-walk>"
    DXL_EXE="$<TARGET_FILE:dxl>"
    DARWIN_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
  add_dependencies(test_closed_loop darwin-walk darwin-sim dxl)
  gtest_discover_tests(test_closed_loop PROPERTIES TIMEOUT 600 DISCOVERY_TIMEOUT 60)
endif()
