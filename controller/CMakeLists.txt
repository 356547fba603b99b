# controller/: the walking controller. core/ = pure pattern generator (Eigen only, no I/O);
# io/ and app/ (robot I/O layer, executable) are added by other work and picked up when present.
foreach(part core io app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
