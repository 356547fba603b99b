# hil/experiment: running darwin-sim and darwin-walk as a pair over a pty and judging runs from their
# logs. Library darwin_experiment (no dependency on sim/ or controller/: it runs their executables)
# and the tool darwin-experiment.
add_library(darwin_experiment STATIC
  src/run_table.cpp
  src/child_process.cpp
  src/pair_run.cpp
  src/bisection.cpp
  src/push_phases.cpp
  src/run_cache.cpp
  src/push_benchmark.cpp
  src/plot.cpp
  src/scenario_text.cpp
  src/paper_experiment.cpp)
target_include_directories(darwin_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_experiment PRIVATE yaml-cpp Threads::Threads)
target_compile_features(darwin_experiment PUBLIC cxx_std_20)

add_executable(darwin-experiment tools/darwin_experiment.cpp)
target_link_libraries(darwin-experiment PRIVATE darwin_experiment CLI11::CLI11)
target_compile_definitions(darwin-experiment PRIVATE DARWIN_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
