# One test target per module, mirroring the module folders.
include(GoogleTest)
foreach(part protocols hil sim controller)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
# The repository itself: no tracked file refers to a path outside it (tests/repo).
add_subdirectory(repo)
