# controller/app: darwin-walk. The walk loop (configuration, schedule, WalkLoop, CSV log) is a library
# so tests can drive it directly; the executable adds the command line and the port.
add_library(darwin_walk_loop STATIC walk_loop.cpp walk_schedule.cpp walk_config.cpp csv_log.cpp operator_panel.cpp fault_policy.cpp)
target_include_directories(darwin_walk_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(darwin_walk_loop PUBLIC darwin_controller_core darwin_controller_io yaml-cpp PRIVATE darwin_yaml_config)

add_executable(darwin-walk darwin_walk.cpp)
target_link_libraries(darwin-walk PRIVATE darwin_walk_loop darwin_hil CLI11::CLI11 Threads::Threads)
