# client/: GL objects (gl/), the renderer (render/), the stream client (net/), and the programs.
foreach(part gl platform render net ui)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
include("${CMAKE_CURRENT_SOURCE_DIR}/programs.cmake")
