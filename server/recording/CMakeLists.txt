# fluidcast::recording — the server's recorder: a broadcaster subscriber that writes frames to
# an MCAP recording on its own thread, with back-pressure instead of loss.
add_library(fluidcast_recording STATIC frame_recorder.cpp)
add_library(fluidcast::recording ALIAS fluidcast_recording)
target_include_directories(fluidcast_recording PUBLIC "${PROJECT_SOURCE_DIR}/server")
target_link_libraries(fluidcast_recording
  PUBLIC fluidcast::mcap fluidcast::protocol Threads::Threads
  PRIVATE fluidcast::warnings)
