add_executable(test_protocols test_packet.cpp test_stream_parser.cpp test_tables_units.cpp)
target_link_libraries(test_protocols PRIVATE darwin_protocols GTest::gtest_main)
gtest_discover_tests(test_protocols)

add_executable(bench_protocols bench_protocols.cpp)
target_link_libraries(bench_protocols PRIVATE darwin_protocols benchmark::benchmark)

# The libFuzzer target fuzz_stream_parser (fuzz/) is built and run by tests/CMakeLists.txt with the others.
