# fluidcast::client_net — the stream client shared by the viewer and the headless client.
add_library(fluidcast_client_net STATIC frame_mailbox.cpp stream_client.cpp)
add_library(fluidcast::client_net ALIAS fluidcast_client_net)
target_include_directories(fluidcast_client_net PUBLIC "${PROJECT_SOURCE_DIR}/client")
target_link_libraries(fluidcast_client_net
  PUBLIC fluidcast::protocol fluidcast::transport Threads::Threads
  PRIVATE fluidcast::warnings Asio::asio spdlog::spdlog fmt::fmt)
