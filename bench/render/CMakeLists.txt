# fluidcast-bench-render: accelerated and seed pipelines over balls x grid on this machine's GL.
add_executable(fluidcast-bench-render bench_render.cpp)
target_link_libraries(fluidcast-bench-render PRIVATE fluidcast::render fluidcast::platform fluidcast::app fluidcast::mcap fluidcast::protocol
  fmt::fmt nlohmann_json::nlohmann_json fluidcast::warnings)
