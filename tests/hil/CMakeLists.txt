# Tests of hil/: BusMaster and SerialLink against a scripted peer on a real pty, and process tests of
# the built `dxl` binary.
add_library(scripted_peer STATIC scripted_peer.cpp)
target_include_directories(scripted_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scripted_peer PUBLIC darwin_protocols Threads::Threads)

add_executable(test_hil
  test_serial_link.cpp
  test_bus_master.cpp
  test_dxl_process.cpp
  test_bus_recording.cpp
  test_bus_tap_replay.cpp
  test_dxl_tap_process.cpp
  test_imu_calibration.cpp
  test_yaml_config.cpp
  ${PROJECT_SOURCE_DIR}/hil/tools/imu_calibration.cpp
  process.cpp
  alloc_counter.cpp)
target_link_libraries(test_hil PRIVATE darwin_hil darwin_yaml_config scripted_peer GTest::gtest_main)
# test_imu_calibration tests the dxl tool's measurement unit (hil/tools/imu_calibration.cpp) in-process.
target_include_directories(test_hil PRIVATE ${PROJECT_SOURCE_DIR}/hil/tools)
target_compile_definitions(test_hil PRIVATE DXL_BINARY="$<TARGET_FILE:dxl>")
add_dependencies(test_hil dxl)
gtest_discover_tests(test_hil DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# dxl imu-calibrate against darwin-sim (ODE plant) holding the robot through
# assets/scenarios/imu-calibration.yaml; darwin-walk, if built, reads the file it writes.
if(TARGET darwin-sim AND TARGET darwin_sim_ode)
  add_executable(test_dxl_imu_calibrate test_dxl_imu_calibrate.cpp process.cpp)
  target_link_libraries(test_dxl_imu_calibrate PRIVATE GTest::gtest_main Threads::Threads)
  target_compile_definitions(test_dxl_imu_calibrate PRIVATE DXL_BINARY="$<TARGET_FILE:dxl>"
                                                            DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>"
                                                            DARWIN_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  add_dependencies(test_dxl_imu_calibrate dxl darwin-sim)
  if(TARGET darwin-walk)
    target_compile_definitions(test_dxl_imu_calibrate PRIVATE DARWIN_WALK_EXE="$<TARGET_FILE:darwin-walk>")
    add_dependencies(test_dxl_imu_calibrate darwin-walk)
  else()
    target_compile_definitions(test_dxl_imu_calibrate PRIVATE DARWIN_WALK_EXE="")
  endif()
  gtest_discover_tests(test_dxl_imu_calibrate DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endif()
add_subdirectory(experiment)
add_subdirectory(view)
