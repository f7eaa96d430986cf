add_executable(fluidcast-bench-record main.cpp)
target_link_libraries(fluidcast-bench-record PRIVATE fluidcast::recording fluidcast::mcap CLI11::CLI11 fmt::fmt fluidcast::warnings)
