# Streaming server and client: unit tests, loopback TCP tests with an in-process server, and
# tests that run the real fluidcast-server process.
fluidcast_test(test_net_unit
  SOURCES test_frame_mailbox.cpp test_auth_token.cpp test_broadcaster.cpp test_synthetic_source.cpp
          test_frame_loop.cpp test_solver_stats.cpp
  LIBS fluidcast::server_net fluidcast::client_net fluidcast::app fluidcast::sources nlohmann_json::nlohmann_json
  LABELS net)
fluidcast_test(test_net_stream
  SOURCES test_streaming.cpp test_hostile_peers.cpp test_control.cpp raw_peer.cpp loopback_server.cpp
  LIBS fluidcast::server_net fluidcast::client_net Asio::asio
  LABELS net integration)
fluidcast_test(test_net_tls
  SOURCES test_tls.cpp raw_peer.cpp loopback_server.cpp
  LIBS fluidcast::server_net fluidcast::client_net fluidcast::test_support Asio::asio OpenSSL::SSL spdlog::spdlog
  LABELS net integration)
fluidcast_test(test_net_process
  SOURCES test_server_process.cpp
  LIBS fluidcast::client_net fluidcast::test_support nlohmann_json::nlohmann_json
  LABELS net integration)
target_compile_definitions(test_net_process PRIVATE
  FLUIDCAST_SERVER_EXE="$<TARGET_FILE:fluidcast-server>")
add_dependencies(test_net_process fluidcast-server)
