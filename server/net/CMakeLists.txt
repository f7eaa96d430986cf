# fluidcast::server_net — frame sources, the simulation loop, the broadcaster and the TCP server.
add_library(fluidcast_server_net STATIC
  auth_token.cpp
  broadcaster.cpp
  frame_loop.cpp
  net_error.cpp
  server_stats.cpp
  session.cpp
  stream_server.cpp
  synthetic_source.cpp)
add_library(fluidcast::server_net ALIAS fluidcast_server_net)
target_include_directories(fluidcast_server_net PUBLIC "${PROJECT_SOURCE_DIR}/server")
target_link_libraries(fluidcast_server_net
  PUBLIC fluidcast::protocol fluidcast::transport Asio::asio Threads::Threads
  PRIVATE fluidcast::warnings spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
