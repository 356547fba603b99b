# Part of the fuzz project tests/fuzz (clang, -fsanitize=fuzzer,address,undefined).
add_executable(fuzz_stream_parser fuzz_stream_parser.cpp)
target_link_libraries(fuzz_stream_parser PRIVATE darwin_protocols)
