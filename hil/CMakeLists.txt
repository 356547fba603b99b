# hil/: host side of the bus - ByteLink (serial port / pty), BusMaster (Dynamixel 1.0 transactions)
# and the `dxl` bench tool. Depends on protocols/, Boost (header-only Asio), CLI11 and Threads only
# (darwin_yaml_config below: yaml-cpp only); never on sim/ or controller/.
add_library(darwin_hil STATIC
  src/byte_link.cpp
  src/termios2.cpp
  src/serial_link.cpp
  src/bus_master.cpp
  src/pty_offer.cpp
  src/bus_recording.cpp
  src/recorded_packets.cpp
  src/bus_tap.cpp
  src/bus_replay.cpp)
target_include_directories(darwin_hil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_hil PUBLIC darwin_protocols Threads::Threads PRIVATE Boost::boost)
target_compile_features(darwin_hil PUBLIC cxx_std_20)
set_target_properties(darwin_hil PROPERTIES POSITION_INDEPENDENT_CODE ON)

# darwin_yaml_config: the one reader of the project's YAML files (darwin-walk's configuration, darwin-sim's
# faults file, scenarios and servo map): key checks, typed reads with ranges, "FILE:LINE:COLUMN: 'key': what".
# Here because controller/ and sim/ may both depend on hil/ (protocols/ stays pure); only yaml-cpp.
add_library(darwin_yaml_config STATIC src/yaml_config.cpp)
target_include_directories(darwin_yaml_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_yaml_config PUBLIC yaml-cpp)
target_compile_features(darwin_yaml_config PUBLIC cxx_std_20)
set_target_properties(darwin_yaml_config PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(dxl tools/dxl.cpp tools/recording_commands.cpp tools/imu_calibrate_command.cpp tools/imu_calibration.cpp)
target_link_libraries(dxl PRIVATE darwin_hil CLI11::CLI11)

# hil/experiment: running darwin-sim and darwin-walk as a pair and judging the run from its logs
# (darwin-experiment). Depends on darwin_hil's neighbours only through the executables it runs.
add_subdirectory(experiment)

# hil/view: darwin-view, the browser view of a run (std, Boost.Beast; the page from npm, web/).
add_subdirectory(view)
