add_executable(fluidcast-bench-record main.cpp)
target_link_libraries(fluidcast-bench-record PRIVATE fluidcast::recording fluidcast::mcap fluidcast::sources
  fluidcast::server_net CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json fluidcast::warnings)
