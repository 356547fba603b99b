add_executable(test_protocols test_packet.cpp test_stream_parser.cpp test_tables_units.cpp)
target_link_libraries(test_protocols PRIVATE darwin_protocols GTest::gtest_main)
gtest_discover_tests(test_protocols)

add_executable(bench_protocols bench_protocols.cpp)
target_link_libraries(bench_protocols PRIVATE darwin_protocols benchmark::benchmark)

# libFuzzer target for the stream parser, built with clang when it is installed (.ci/install-deps
# installs it), and a short fuzz run as part of the tests. The run must find nothing.
set(DARWIN_FUZZ_SECONDS 30 CACHE STRING "Seconds the stream-parser fuzz test runs")
find_program(CLANGXX_EXECUTABLE NAMES clang++ clang++-14)
if(CLANGXX_EXECUTABLE)
  include(ExternalProject)
  ExternalProject_Add(fuzz_protocols
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz
    BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/fuzz
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${CLANGXX_EXECUTABLE} -DCMAKE_BUILD_TYPE=RelWithDebInfo
    BUILD_ALWAYS ON
    INSTALL_COMMAND "")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
  add_test(NAME fuzz_stream_parser
    COMMAND ${CMAKE_CURRENT_BINARY_DIR}/fuzz/fuzz_stream_parser
            -max_total_time=${DARWIN_FUZZ_SECONDS} -seed=1 -print_final_stats=1
            ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds)
  set_tests_properties(fuzz_stream_parser PROPERTIES TIMEOUT 300 LABELS fuzz)
else()
  message(STATUS "clang++ not found: the stream-parser fuzz target is not built")
endif()
