# darwin_controller_core: walking pattern generator of the paper (planner, ZMP reference, preview
# control, swing foot, leg IK). Depends on Eigen only: no I/O, no sim/, no protocols/.
add_library(darwin_controller_core
  src/dare.cpp
  src/cart_table.cpp
  src/preview_control.cpp
  src/lipm.cpp
  src/capture_point.cpp
  src/step_adjuster.cpp
  src/footstep_planner.cpp
  src/zmp_reference.cpp
  src/swing_trajectory.cpp
  src/leg_kinematics.cpp
  src/walking_pattern_generator.cpp
  src/compliance.cpp
  src/servo_lag.cpp
  src/swing_feedback.cpp
  src/balance.cpp
  src/body_mass.cpp
  src/state_estimator.cpp
  src/fuzzy_supervisor.cpp
)
target_include_directories(darwin_controller_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_controller_core PUBLIC Eigen3::Eigen)
target_compile_features(darwin_controller_core PUBLIC cxx_std_20)
