# Tests of controller/deploy: the static i686 build (fixture deploy_i686_build: darwin-deploy
# --build-only into this build folder's i686/), the emulated walk on darwin-sim, darwin-deploy to a
# local sshd. Label "deploy" (ctest -L deploy / -LE deploy).
set(DARWIN_I686_TEST_BUILD ${CMAKE_CURRENT_BINARY_DIR}/i686)
add_test(NAME deploy_i686_build
         COMMAND ${CMAKE_SOURCE_DIR}/controller/deploy/darwin-deploy --build-only --build-dir ${DARWIN_I686_TEST_BUILD})
# The build uses both cores: ctest -j2 runs nothing beside it.
set_tests_properties(deploy_i686_build PROPERTIES FIXTURES_SETUP deploy_i686 TIMEOUT 1800 PROCESSORS 2 LABELS deploy)

add_executable(test_deploy test_deploy.cpp)
target_link_libraries(test_deploy PRIVATE darwin_experiment GTest::gtest_main)
target_compile_definitions(test_deploy PRIVATE
  DARWIN_I686_BUILD_DIR="${DARWIN_I686_TEST_BUILD}"
  DARWIN_DEPLOY_SCRIPT="${CMAKE_SOURCE_DIR}/controller/deploy/darwin-deploy"
  DARWIN_DEPLOY_DIR="${CMAKE_SOURCE_DIR}/controller/deploy"
  DARWIN_SIM_EXE="$<TARGET_FILE:darwin-sim>"
  DARWIN_WALK_EXE="$<TARGET_FILE:darwin-walk>"
  DARWIN_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
add_dependencies(test_deploy darwin-sim darwin-walk)
gtest_discover_tests(test_deploy DISCOVERY_TIMEOUT 30
                     PROPERTIES FIXTURES_REQUIRED deploy_i686 TIMEOUT 600 LABELS deploy)
