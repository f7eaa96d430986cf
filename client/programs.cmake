# The client programs. Included from client/CMakeLists.txt.
add_executable(fluidcast-viewer viewer_main.cpp)
target_link_libraries(fluidcast-viewer PRIVATE fluidcast::protocol fluidcast::app fluidcast::warnings)
add_executable(fluidcast-headless headless_main.cpp)
target_link_libraries(fluidcast-headless PRIVATE fluidcast::protocol fluidcast::app fluidcast::warnings)
