# protocols/: pure Dynamixel 1.0 library. No I/O, no threads, no dependencies beyond the C++ library.
add_library(darwin_protocols STATIC
  src/packet.cpp
  src/stream_parser.cpp
  src/control_table.cpp)
target_include_directories(darwin_protocols PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(darwin_protocols PUBLIC cxx_std_20)
set_target_properties(darwin_protocols PROPERTIES POSITION_INDEPENDENT_CODE ON)
