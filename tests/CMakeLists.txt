# One test target per module, mirroring the module folders.
include(GoogleTest)
foreach(part protocols hil sim controller)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
# The repository itself: no tracked file refers to a path outside it (tests/repo).
add_subdirectory(repo)

# libFuzzer targets, one per input surface, each next to its module's tests (tests/<module>/fuzz),
# all built by one stand-alone clang project, tests/fuzz (ExternalProject: the main build keeps its
# compiler), with -fsanitize=fuzzer,address,undefined. Each runs briefly as a test (label fuzz) and
# must find nothing. tests/fuzz/README.md: input layouts, seeds, longer runs, results.
set(DARWIN_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz test runs")
find_program(CLANGXX_EXECUTABLE NAMES clang++ clang++-14)
find_program(CLANG_EXECUTABLE NAMES clang clang-14)
if(CLANGXX_EXECUTABLE AND CLANG_EXECUTABLE)
  include(ExternalProject)
  set(fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  set(fuzz_args -DCMAKE_CXX_COMPILER=${CLANGXX_EXECUTABLE} -DCMAKE_C_COMPILER=${CLANG_EXECUTABLE}
                -DCMAKE_BUILD_TYPE=)
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    list(APPEND fuzz_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  ExternalProject_Add(darwin_fuzz
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz
    BINARY_DIR ${fuzz_bin}
    CMAKE_ARGS ${fuzz_args}
    BUILD_ALWAYS ON
    INSTALL_COMMAND "")

  # Seeds: the shipped files a loader reads, copied here, and each target's own seeds/ folder.
  set(seeds ${CMAKE_CURRENT_BINARY_DIR}/fuzz-seeds)
  file(GLOB scenario_files ${CMAKE_SOURCE_DIR}/assets/scenarios/*.yaml)
  file(COPY ${scenario_files} DESTINATION ${seeds}/scenario)
  file(COPY ${CMAKE_SOURCE_DIR}/assets/darwin-op.urdf DESTINATION ${seeds}/urdf)
  file(COPY ${CMAKE_SOURCE_DIR}/assets/controller/default.yaml DESTINATION ${seeds}/walk_config)

  # name | module folder | seed folders | dictionary (or -)
  set(fuzz_targets
    "stream_parser|protocols|${CMAKE_CURRENT_SOURCE_DIR}/protocols/fuzz/seeds|-"
    "bus|sim|${CMAKE_CURRENT_SOURCE_DIR}/sim/fuzz/seeds/bus|-"
    "faults|sim|${CMAKE_CURRENT_SOURCE_DIR}/sim/fuzz/seeds/faults|faults.dict"
    "scenario|sim|${seeds}/scenario,${CMAKE_CURRENT_SOURCE_DIR}/sim/fuzz/seeds/scenario|scenario.dict"
    "urdf|sim|${seeds}/urdf,${CMAKE_CURRENT_SOURCE_DIR}/sim/fuzz/seeds/urdf|urdf.dict"
    "walk_config|controller|${seeds}/walk_config,${CMAKE_CURRENT_SOURCE_DIR}/controller/fuzz/seeds/walk_config|walk_config.dict")
  foreach(entry ${fuzz_targets})
    string(REPLACE "|" ";" fields "${entry}")
    list(GET fields 0 name)
    list(GET fields 1 module)
    list(GET fields 2 seed_dirs)
    list(GET fields 3 dict)
    string(REPLACE "," ";" seed_dirs "${seed_dirs}")
    set(options -max_total_time=${DARWIN_FUZZ_SECONDS} -seed=1 -timeout=10 -print_final_stats=1
                -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-artifacts/${name}-)
    if(NOT dict STREQUAL "-")
      list(APPEND options -dict=${CMAKE_CURRENT_SOURCE_DIR}/${module}/fuzz/${dict})
    endif()
    # New inputs go to the first folder (kept between runs); the seed folders are only read. A crash
    # is saved as fuzz-artifacts/NAME-crash-SHA1 (run the target on that file to reproduce it).
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/fuzz-artifacts)
    add_test(NAME fuzz_${name}
             COMMAND ${fuzz_bin}/fuzz_${name} ${options} ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus/${name} ${seed_dirs}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
    set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
  endforeach()
else()
  message(STATUS "clang/clang++ not found: the fuzz targets (tests/fuzz) are not built")
endif()
