# controller/deploy: the static i686 build of darwin-walk and dxl for the DARwIn-OP's own PC.
# A project of its own, never added by controller/CMakeLists.txt (the main build stays native):
#   cmake -S controller/deploy -B build/i686 -G Ninja -DCMAKE_TOOLCHAIN_FILE=controller/deploy/i686-static.cmake
#   cmake --build build/i686            # -> build/i686/controller/app/darwin-walk, build/i686/hil/dxl
# It reuses the tree's own CMakeLists of protocols/, hil/ and controller/ (EXCLUDE_FROM_ALL) and builds
# only the two executables. darwin-deploy runs exactly this.
cmake_minimum_required(VERSION 3.22)
project(darwin_deploy VERSION 0.1 LANGUAGES C CXX)

get_filename_component(DARWIN_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)

if(NOT CMAKE_EXE_LINKER_FLAGS MATCHES "-static")
  message(FATAL_ERROR "controller/deploy builds static executables only: configure with "
                      "-DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/i686-static.cmake")
endif()

# The same Debian 12 packages as the main build, header-only ones shared between architectures; the
# one compiled library, yaml-cpp, is the i386 package's static archive.
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(Boost_NO_BOOST_CMAKE ON)                     # Asio is header-only; BoostConfig.cmake is amd64's
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# libyaml-cpp-dev:i386, unpacked by ./install-deps (it cannot be installed next to the amd64 one).
set(DARWIN_I386_DEPS "${DARWIN_ROOT}/build/deps-i386" CACHE PATH "where install-deps unpacked the i386 packages")
find_library(DARWIN_YAML_CPP_STATIC NAMES libyaml-cpp.a
             PATHS "${DARWIN_I386_DEPS}/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}" NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
if(NOT DARWIN_YAML_CPP_STATIC OR NOT EXISTS "${DARWIN_I386_DEPS}/usr/include/yaml-cpp/yaml.h")
  message(FATAL_ERROR "libyaml-cpp.a for ${CMAKE_LIBRARY_ARCHITECTURE} not found under ${DARWIN_I386_DEPS} "
                      "(run controller/deploy/install-deps; it unpacks Debian's libyaml-cpp-dev:i386 there)")
endif()
add_library(yaml-cpp STATIC IMPORTED)            # the name the tree's CMakeLists link against
set_target_properties(yaml-cpp PROPERTIES IMPORTED_LOCATION "${DARWIN_YAML_CPP_STATIC}"
                      INTERFACE_INCLUDE_DIRECTORIES "${DARWIN_I386_DEPS}/usr/include")

add_subdirectory(${DARWIN_ROOT}/protocols protocols EXCLUDE_FROM_ALL)
add_subdirectory(${DARWIN_ROOT}/hil hil EXCLUDE_FROM_ALL)
add_subdirectory(${DARWIN_ROOT}/controller controller EXCLUDE_FROM_ALL)
set_target_properties(darwin_protocols darwin_hil darwin_yaml_config PROPERTIES POSITION_INDEPENDENT_CODE OFF)

add_custom_target(static_binaries ALL)
add_dependencies(static_binaries darwin-walk dxl)
