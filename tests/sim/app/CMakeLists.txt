# Conformance tests of the real darwin-sim process over a pty (hil BusMaster / raw fd), the dxl tool
# against it, and the pty latency benchmark (bench_sim_bus, not a ctest test).
add_executable(test_sim_app conformance_test.cpp dxl_tool_test.cpp physics_over_bus_test.cpp bus_tap_test.cpp first_reply_test.cpp)
target_link_libraries(test_sim_app PRIVATE darwin_hil darwin_protocols GTest::gtest_main Threads::Threads)
target_compile_definitions(test_sim_app PRIVATE DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>"
                                               DARWIN_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
if(TARGET dxl)
  target_compile_definitions(test_sim_app PRIVATE DXL_EXE="$<TARGET_FILE:dxl>")
  add_dependencies(test_sim_app dxl)
else()
  # Without the hil tool the dxl tests are skipped (they need its scan/power subcommands).
  target_compile_definitions(test_sim_app PRIVATE DXL_EXE="")
endif()
if(TARGET darwin_sim_ode)
  target_compile_definitions(test_sim_app PRIVATE DARWIN_SIM_TEST_HAVE_ODE=1)
endif()
if(TARGET darwin-walk)
  # The bus tap acceptance tests record darwin-walk walking darwin-sim through `dxl tap`.
  target_compile_definitions(test_sim_app PRIVATE DARWIN_WALK_EXE="$<TARGET_FILE:darwin-walk>")
  add_dependencies(test_sim_app darwin-walk)
else()
  target_compile_definitions(test_sim_app PRIVATE DARWIN_WALK_EXE="")
endif()
add_dependencies(test_sim_app darwin-sim)
gtest_discover_tests(test_sim_app DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 120)

add_executable(bench_sim_bus bench_sim_bus.cpp)
target_link_libraries(bench_sim_bus PRIVATE darwin_protocols Threads::Threads)
target_compile_definitions(bench_sim_bus PRIVATE DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>")
add_dependencies(bench_sim_bus darwin-sim)

# Real-time factor of the ODE plant alone, of darwin-sim in lockstep serving a client that does one
# SYNC_WRITE + BULK_READ per period, and of the darwin-walk closed loop (not a ctest test).
if(TARGET darwin_sim_ode AND TARGET darwin-walk)
  add_executable(bench_sim_lockstep bench_sim_lockstep.cpp)
  target_link_libraries(bench_sim_lockstep PRIVATE darwin_sim_ode darwin_hil darwin_protocols Threads::Threads)
  target_compile_definitions(bench_sim_lockstep PRIVATE DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>"
                                                        DARWIN_WALK_EXE="$<TARGET_FILE:darwin-walk>")
  add_dependencies(bench_sim_lockstep darwin-sim darwin-walk)
endif()

# Closed-loop convergence study of the ODE solver settings: darwin-walk walking darwin-sim at a ladder of
# QuickStep iterations against a reference, judged from ground truth (prints a table; not a ctest
# test). Only its --smoke mode (one 3 s walk at two settings) runs in ctest, to prove the chain works.
if(TARGET darwin_sim_ode AND TARGET darwin-walk)
  add_executable(bench_sim_convergence bench_sim_convergence.cpp)
  target_link_libraries(bench_sim_convergence PRIVATE darwin_experiment darwin_protocols CLI11::CLI11)
  target_compile_definitions(bench_sim_convergence PRIVATE
    DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>"
    DARWIN_WALK_EXE="$<TARGET_FILE:darwin-walk>")
  add_dependencies(bench_sim_convergence darwin-sim darwin-walk)
  add_test(NAME bench_sim_convergence_smoke COMMAND bench_sim_convergence --smoke)
  set_tests_properties(bench_sim_convergence_smoke PROPERTIES TIMEOUT 60)
endif()
