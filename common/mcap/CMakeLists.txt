# fluidcast::mcap — MCAP writer, reader and verifier written from the specification, and the
# fluidcast recording layout on top (docs/recording-format.md). Shared by server and client.
find_package(ZLIB REQUIRED)
add_library(fluidcast_mcap STATIC
  compression.cpp
  mcap_reader.cpp
  mcap_verifier.cpp
  mcap_writer.cpp
  random_access_file.cpp
  recording_reader.cpp
  recording_writer.cpp
  records.cpp)
add_library(fluidcast::mcap ALIAS fluidcast_mcap)
target_include_directories(fluidcast_mcap PUBLIC "${PROJECT_SOURCE_DIR}/common")
target_link_libraries(fluidcast_mcap
  PUBLIC fluidcast::protocol fluidcast::schemas fmt::fmt
  PRIVATE fluidcast::warnings zstd::zstd lz4::lz4 ZLIB::ZLIB)
