# Tests of controller/app: darwin-walk's configuration and its walk loop (WalkLoop against a fake
# robot); the darwin-walk process itself is tested in closed_loop/.
add_executable(test_controller_app test_walk_config.cpp test_walk_loop.cpp test_operator_panel.cpp test_fault_policy.cpp)
target_link_libraries(test_controller_app PRIVATE darwin_walk_loop GTest::gtest_main)
target_compile_definitions(test_controller_app PRIVATE
  DARWIN_DEFAULT_WALK_CONFIG="${CMAKE_SOURCE_DIR}/assets/controller/default.yaml")
gtest_discover_tests(test_controller_app)
