# controller/app: the darwin-walk executable (CLI, YAML config, control loop).
add_executable(darwin-walk darwin_walk.cpp walk_config.cpp csv_log.cpp)
target_include_directories(darwin-walk PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(darwin-walk PRIVATE darwin_controller_core darwin_controller_io darwin_hil
                      yaml-cpp CLI11::CLI11 Threads::Threads)
