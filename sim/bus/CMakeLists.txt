# sim/bus: byte-exact CM730 (fw 0x13), MX-28 (fw 0x1E) and FSR firmware behind the Plant interface, the
# pure byte-in/byte-out bus engine, fault injection and the ideal test plant. No I/O (but reading the faults
# file), no threads. The faults file is read with hil's darwin_yaml_config.
add_library(darwin_sim_bus STATIC
  src/device.cpp
  src/receiver.cpp
  src/dxl_firmware.cpp
  src/mx28.cpp
  src/fsr.cpp
  src/cm730.cpp
  src/faults.cpp
  src/bus.cpp
  src/ideal_plant.cpp)
target_include_directories(darwin_sim_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_sim_bus PUBLIC darwin_protocols darwin_sim_plant_api PRIVATE darwin_yaml_config)
target_compile_features(darwin_sim_bus PUBLIC cxx_std_20)
set_target_properties(darwin_sim_bus PROPERTIES POSITION_INDEPENDENT_CODE ON)
