# Tests of controller/app: darwin-walk's configuration (the process itself is tested in closed_loop/).
add_executable(test_controller_app test_walk_config.cpp ${CMAKE_SOURCE_DIR}/controller/app/walk_config.cpp)
target_include_directories(test_controller_app PRIVATE ${CMAKE_SOURCE_DIR}/controller/app)
target_link_libraries(test_controller_app PRIVATE darwin_controller_core darwin_controller_io yaml-cpp GTest::gtest_main)
target_compile_definitions(test_controller_app PRIVATE
  DARWIN_DEFAULT_WALK_CONFIG="${CMAKE_SOURCE_DIR}/assets/controller/default.yaml")
gtest_discover_tests(test_controller_app)
