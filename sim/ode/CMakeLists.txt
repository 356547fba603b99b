# darwin_sim_ode: the DARwIn-OP as an ODE rigid-body plant behind darwin::sim::Plant.
add_library(darwin_sim_ode
  src/model.cpp
  src/mx28.cpp
  src/scenario.cpp
  src/imu_model.cpp
  src/fsr_model.cpp
  src/start_pose.cpp
  src/scenario_events.cpp
  src/held_trunk.cpp
  src/check_config.cpp
  src/ode_world.cpp
  src/ode_plant.cpp
  src/ground_truth_log.cpp)
target_include_directories(darwin_sim_ode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_sim_ode
  PUBLIC darwin_sim_plant_api Eigen3::Eigen
  PRIVATE PkgConfig::ODE PkgConfig::URDFDOM darwin_yaml_config)
target_compile_definitions(darwin_sim_ode PRIVATE
  DARWIN_SIM_ODE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
