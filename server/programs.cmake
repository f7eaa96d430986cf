# The server-side programs. Included from server/CMakeLists.txt.
add_executable(fluidcast-server main.cpp)
target_link_libraries(fluidcast-server PRIVATE fluidcast::protocol fluidcast::app fluidcast::warnings)
