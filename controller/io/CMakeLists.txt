# controller/io: the robot behind the bus, as the controller sees it (DxlRobot over hil::BusMaster).
add_library(darwin_controller_io STATIC src/dxl_robot.cpp)
target_include_directories(darwin_controller_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(darwin_controller_io PUBLIC darwin_hil darwin_protocols)
