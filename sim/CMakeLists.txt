# sim/: the simulated DARwIn-OP. bus/ = byte-exact CM730, MX-28 and FSR firmware behind a Plant;
# ode/ = the ODE physics plant; app/ = the darwin-sim executable that serves the bus on a pty or serial port.
add_library(darwin_sim_plant_api INTERFACE)
target_include_directories(darwin_sim_plant_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
foreach(part bus ode app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
