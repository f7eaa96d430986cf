# FlatBuffers code and the binary schema (.bfbs, embedded in recordings) are generated into the
# build tree by flatc at build time; nothing generated is committed.
set(_fbs "${CMAKE_CURRENT_SOURCE_DIR}/fluidcast.fbs")
set(_out "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(_header "${_out}/fluidcast/fluidcast_generated.h")
set(_bfbs "${_out}/fluidcast.bfbs")
set(_bfbs_cpp "${_out}/fluidcast_bfbs.cpp")

add_custom_command(
  OUTPUT "${_header}"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${_out}/fluidcast"
  COMMAND flatbuffers::flatc --cpp --scoped-enums -o "${_out}/fluidcast" "${_fbs}"
  DEPENDS "${_fbs}"
  COMMENT "flatc: generating C++ from fluidcast.fbs"
  VERBATIM)
add_custom_command(
  OUTPUT "${_bfbs}"
  COMMAND flatbuffers::flatc --binary --schema -o "${_out}" "${_fbs}"
  DEPENDS "${_fbs}"
  COMMENT "flatc: generating the binary schema fluidcast.bfbs"
  VERBATIM)
add_custom_command(
  OUTPUT "${_bfbs_cpp}"
  COMMAND "${CMAKE_COMMAND}" -DINPUT=${_bfbs} -DOUTPUT=${_bfbs_cpp} -DSYMBOL=fluidcast_bfbs
          -P "${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake"
  DEPENDS "${_bfbs}" "${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake"
  VERBATIM)

add_library(fluidcast_schemas STATIC "${_header}" "${_bfbs_cpp}")
add_library(fluidcast::schemas ALIAS fluidcast_schemas)
target_include_directories(fluidcast_schemas PUBLIC "${_out}")
target_link_libraries(fluidcast_schemas PUBLIC flatbuffers::flatbuffers)
