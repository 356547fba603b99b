# darwin-sim: serves the emulated bus (sim/bus) on a pty or a serial port. Uses hil's serial line set-up;
# offers the ODE plant (sim/ode) when that library is part of the build.
add_executable(darwin-sim
  src/main.cpp
  src/options.cpp
  src/server.cpp)
target_link_libraries(darwin-sim PRIVATE darwin_sim_bus darwin_hil CLI11::CLI11 Boost::boost Threads::Threads)
if(TARGET darwin_sim_ode)
  target_link_libraries(darwin-sim PRIVATE darwin_sim_ode)
  target_compile_definitions(darwin-sim PRIVATE DARWIN_SIM_HAVE_ODE=1)
endif()
