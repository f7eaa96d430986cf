# fluidcast-bench-stream: encoding cost, delivery to N loopback clients, latency, slowdown.
add_executable(fluidcast-bench-stream main.cpp)
target_link_libraries(fluidcast-bench-stream PRIVATE fluidcast::server_net fluidcast::client_net fluidcast::sources
  fluidcast::warnings Asio::asio CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json spdlog::spdlog)
# Beside fluidcast-bench, which runs it as `fluidcast-bench stream`.
