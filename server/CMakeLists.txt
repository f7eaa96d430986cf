# server/: the numerical core (sph/), networking (net/), frame sources, the recorder, programs.
foreach(part sph net recording)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
include("${CMAKE_CURRENT_SOURCE_DIR}/programs.cmake")
