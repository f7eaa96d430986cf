# fluidcast::protocol — framing, message encoding and decoding: the wire contract.
add_library(fluidcast_protocol STATIC message_parser.cpp messages.cpp)
add_library(fluidcast::protocol ALIAS fluidcast_protocol)
target_include_directories(fluidcast_protocol PUBLIC "${PROJECT_SOURCE_DIR}/common")
target_link_libraries(fluidcast_protocol
  PUBLIC fluidcast::schemas
  PRIVATE fluidcast::warnings fmt::fmt)
