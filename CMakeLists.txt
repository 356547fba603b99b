cmake_minimum_required(VERSION 3.22)
project(darwin_walk VERSION 0.1 LANGUAGES C CXX)

# One build for everything: the pure protocol library, the host side (hil/), the simulated robot (sim/)
# and the walking controller (controller/). controller/ and sim/ never link each other.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)

# The sanitizer build of the whole tree (.ci/sanitize, tests/README.md): AddressSanitizer and
# UndefinedBehaviorSanitizer, every UB report fatal, -O1 -g after whatever the build type asks for.
option(DARWIN_SANITIZE "Build everything with g++ -fsanitize=address,undefined (.ci/sanitize)" OFF)
if(DARWIN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian 12 package (see .ci/install-deps), found the CMake way.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)               # Asio is header-only
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

enable_testing()

add_subdirectory(protocols)
add_subdirectory(hil)
add_subdirectory(sim)
add_subdirectory(controller)
add_subdirectory(tests)
