# The client programs. Included from client/CMakeLists.txt. fluidcast_client_frame_source also
# holds the options both programs share (frame input, rendering).
add_library(fluidcast_client_frame_source STATIC frame_source_options.cpp stream_frame_source.cpp frame_renderer.cpp
  recording_frame_sources.cpp render_options.cpp)
target_include_directories(fluidcast_client_frame_source PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(fluidcast_client_frame_source PUBLIC fluidcast::render fluidcast::client_net fluidcast::mcap fluidcast::ui_model CLI11::CLI11 PRIVATE fluidcast::app fmt::fmt fluidcast::warnings)

add_executable(fluidcast-viewer viewer_main.cpp)
target_link_libraries(fluidcast-viewer PRIVATE fluidcast_client_frame_source fluidcast::render fluidcast::platform fluidcast::overlay glfw
  fluidcast::protocol fluidcast::app fmt::fmt fluidcast::warnings)
add_executable(fluidcast-headless headless_main.cpp)
target_link_libraries(fluidcast-headless PRIVATE fluidcast_client_frame_source fluidcast::render fluidcast::platform fluidcast::overlay
  fluidcast::protocol fluidcast::app fmt::fmt fluidcast::warnings)
