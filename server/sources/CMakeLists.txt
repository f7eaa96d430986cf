# fluidcast::sources — the frame sources in front of the broadcaster: the live SPH simulation
# and the replay of a recording — and the recorder, one more (lossless) broadcaster subscriber.
add_library(fluidcast_sources STATIC live_source.cpp replay_source.cpp recorder_sink.cpp)
add_library(fluidcast::sources ALIAS fluidcast_sources)
target_include_directories(fluidcast_sources PUBLIC "${PROJECT_SOURCE_DIR}/server")
target_link_libraries(fluidcast_sources
  PUBLIC fluidcast::server_net fluidcast::recording fluidcast::mcap fluidcast::sph fluidcast::scene fluidcast::protocol
  PRIVATE fluidcast::warnings)
