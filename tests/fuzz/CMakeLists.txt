# The libFuzzer targets of every module (tests/fuzz/README.md), one stand-alone project built with
# clang by tests/CMakeLists.txt (ExternalProject: the main build stays g++). The code a target fuzzes
# is compiled here with coverage instrumentation, ASan and UBSan, like the targets themselves: the
# modules' own CMakeLists for protocols/ and sim/bus, the loader sources alone for sim/ode and
# controller/app. Code only linked for the range checks after a load (controller/core) is compiled
# plainly: it is not what is fuzzed, and instrumenting its Eigen code would double the build.
cmake_minimum_required(VERSION 3.22)
project(darwin_fuzz LANGUAGES C CXX)

get_filename_component(DARWIN_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})   # every target in the top folder
add_compile_options(-O1)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

# Not instrumented (above).
add_subdirectory(${DARWIN_ROOT}/controller/core controller/core EXCLUDE_FROM_ALL)

# Everything below: instrumented. Only the fuzz executables link libFuzzer's main.
add_compile_options(-g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined
                    -fno-sanitize-recover=undefined)
add_link_options(-fsanitize=fuzzer,address,undefined)

add_subdirectory(${DARWIN_ROOT}/protocols protocols EXCLUDE_FROM_ALL)
# hil's YAML reader, as hil/CMakeLists.txt defines it (the rest of hil needs Boost.Asio and is not
# fuzzed here), for the loaders that read their files with it.
set(DARWIN_FUZZ_YAML yaml-cpp)
if(EXISTS ${DARWIN_ROOT}/hil/src/yaml_config.cpp)
  add_library(darwin_yaml_config STATIC ${DARWIN_ROOT}/hil/src/yaml_config.cpp)
  target_include_directories(darwin_yaml_config PUBLIC ${DARWIN_ROOT}/hil/include)
  target_link_libraries(darwin_yaml_config PUBLIC yaml-cpp)
  set(DARWIN_FUZZ_YAML darwin_yaml_config)
endif()
add_library(darwin_sim_plant_api INTERFACE)   # as in sim/CMakeLists.txt
target_include_directories(darwin_sim_plant_api INTERFACE ${DARWIN_ROOT}/sim/include)
add_subdirectory(${DARWIN_ROOT}/sim/bus sim/bus EXCLUDE_FROM_ALL)

# fuzz_support.hpp for every target.
add_library(darwin_fuzz_support INTERFACE)
target_include_directories(darwin_fuzz_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(${DARWIN_ROOT}/tests/protocols/fuzz targets/protocols)
add_subdirectory(${DARWIN_ROOT}/tests/sim/fuzz targets/sim)
add_subdirectory(${DARWIN_ROOT}/tests/controller/fuzz targets/controller)
