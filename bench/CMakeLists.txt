# fluidcast-bench <name> runs the benchmark program fluidcast-bench-<name> that sits beside it.
# Each benchmark prints a table, and with --json machine-readable figures.
add_executable(fluidcast-bench main.cpp)
target_link_libraries(fluidcast-bench PRIVATE fluidcast::warnings)
foreach(part sph scene stream render record experiments)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
