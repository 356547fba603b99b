# Tests of hil/view (darwin-view). test_view_logs: its log reading and its servo map, in-process (gtest).
# The page in headless Chromium, driven by puppeteer-core (hil/view/web's npm packages) from node's test
# runner, one ctest each: view_replay, view_bad_input, view_live, on a walk the fixture view_record_walk
# records with darwin-sim and darwin-walk. Screenshots are kept in ${CMAKE_CURRENT_BINARY_DIR}/run.
add_executable(test_view_logs test_view_logs.cpp)
target_link_libraries(test_view_logs PRIVATE darwin_view yaml-cpp GTest::gtest_main)
target_compile_definitions(test_view_logs PRIVATE DARWIN_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
gtest_discover_tests(test_view_logs DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

find_program(DARWIN_CHROMIUM NAMES chromium chromium-browser)
if(NOT DARWIN_VIEW_HAVE_WEB OR NOT DARWIN_CHROMIUM OR NOT TARGET darwin-sim OR NOT TARGET darwin-walk OR NOT TARGET darwin_sim_ode)
  message(WARNING "tests/hil/view: the browser tests of darwin-view need node and npm (the page), chromium, and "
                  "darwin-sim with the ODE plant and darwin-walk: not registered. ./.ci/install-deps installs the packages.")
  return()
endif()
set(args --view $<TARGET_FILE:darwin-view> --sim $<TARGET_FILE:darwin-sim> --walk $<TARGET_FILE:darwin-walk>
         --chromium ${DARWIN_CHROMIUM} --modules ${DARWIN_VIEW_NODE_MODULES} --assets ${PROJECT_SOURCE_DIR}/assets
         --out ${CMAKE_CURRENT_BINARY_DIR}/run)
add_test(NAME view_record_walk COMMAND ${DARWIN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/record_walk.mjs ${args})
set_tests_properties(view_record_walk PROPERTIES FIXTURES_SETUP view_walk TIMEOUT 60)
foreach(name replay bad_input live)
  add_test(NAME view_${name} COMMAND ${DARWIN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/view_${name}_test.mjs ${args})
  set_tests_properties(view_${name} PROPERTIES FIXTURES_REQUIRED view_walk TIMEOUT 300 RESOURCE_LOCK darwin_view_browser)
endforeach()
