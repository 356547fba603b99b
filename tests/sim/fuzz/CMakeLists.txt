# Part of the fuzz project tests/fuzz (clang, -fsanitize=fuzzer,address,undefined).
add_executable(fuzz_bus fuzz_bus.cpp)
target_link_libraries(fuzz_bus PRIVATE darwin_sim_bus darwin_fuzz_support)

add_executable(fuzz_faults fuzz_faults.cpp)
target_link_libraries(fuzz_faults PRIVATE darwin_sim_bus darwin_fuzz_support)

# sim/ode's two loaders, without the ODE plant they feed.
set(ODE_DIR ${DARWIN_ROOT}/sim/ode)
add_executable(fuzz_scenario fuzz_scenario.cpp ${ODE_DIR}/src/scenario.cpp)
target_include_directories(fuzz_scenario PRIVATE ${ODE_DIR}/include)
target_link_libraries(fuzz_scenario PRIVATE darwin_sim_plant_api Eigen3::Eigen ${DARWIN_FUZZ_YAML} darwin_fuzz_support)

add_executable(fuzz_urdf fuzz_urdf.cpp ${ODE_DIR}/src/model.cpp)
target_include_directories(fuzz_urdf PRIVATE ${ODE_DIR}/include)
target_link_libraries(fuzz_urdf PRIVATE darwin_sim_plant_api Eigen3::Eigen PkgConfig::URDFDOM ${DARWIN_FUZZ_YAML}
                      darwin_fuzz_support)
target_compile_definitions(fuzz_urdf PRIVATE DARWIN_FUZZ_ASSETS_DIR="${DARWIN_ROOT}/assets")
