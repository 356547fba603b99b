# Part of the fuzz project tests/fuzz (clang, -fsanitize=fuzzer,address,undefined). The loader and
# the range checks it calls are compiled here: controller/app's library would bring the whole robot
# I/O layer (hil, Boost.Asio) that the configuration does not use.
set(APP_DIR ${DARWIN_ROOT}/controller/app)
add_executable(fuzz_walk_config fuzz_walk_config.cpp ${APP_DIR}/walk_config.cpp ${APP_DIR}/fault_policy.cpp)
target_include_directories(fuzz_walk_config PRIVATE ${APP_DIR} ${DARWIN_ROOT}/controller/io/include ${DARWIN_ROOT}/hil/include)
target_link_libraries(fuzz_walk_config PRIVATE darwin_controller_core darwin_protocols ${DARWIN_FUZZ_YAML} yaml-cpp
                      darwin_fuzz_support)
