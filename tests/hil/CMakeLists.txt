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
  process.cpp
  alloc_counter.cpp)
target_link_libraries(test_hil PRIVATE darwin_hil scripted_peer GTest::gtest_main)
target_compile_definitions(test_hil PRIVATE DXL_BINARY="$<TARGET_FILE:dxl>")
add_dependencies(test_hil dxl)
gtest_discover_tests(test_hil DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
add_subdirectory(experiment)
