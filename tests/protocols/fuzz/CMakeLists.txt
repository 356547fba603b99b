# Stand-alone project built with clang (-fsanitize=fuzzer) by tests/protocols/CMakeLists.txt.
cmake_minimum_required(VERSION 3.22)
project(darwin_protocols_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(PROTOCOLS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../../protocols)
add_executable(fuzz_stream_parser
  fuzz_stream_parser.cpp
  ${PROTOCOLS_DIR}/src/packet.cpp
  ${PROTOCOLS_DIR}/src/stream_parser.cpp)
target_include_directories(fuzz_stream_parser PRIVATE ${PROTOCOLS_DIR}/include)
target_compile_options(fuzz_stream_parser PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(fuzz_stream_parser PRIVATE -fsanitize=fuzzer,address,undefined)
