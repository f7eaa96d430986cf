# fluidcast::transport — one connection's byte stream, plain TCP or TLS (Asio's SSL streams over
# OpenSSL), and the TLS contexts and command-line flags of server and clients.
add_library(fluidcast_transport STATIC byte_stream.cpp tls_context.cpp tls_options.cpp)
add_library(fluidcast::transport ALIAS fluidcast_transport)
target_include_directories(fluidcast_transport PUBLIC "${PROJECT_SOURCE_DIR}/common")
target_link_libraries(fluidcast_transport
  PUBLIC Asio::asio OpenSSL::SSL OpenSSL::Crypto CLI11::CLI11 Threads::Threads
  PRIVATE fluidcast::warnings fmt::fmt spdlog::spdlog)
