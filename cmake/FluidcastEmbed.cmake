# fluidcast_embed(<target> <symbol> <file>): compiles <file>'s bytes into <target> as
# `fluidcast::embedded::<symbol>` (unsigned char[], NUL-terminated) and `<symbol>_size`, so
# programs carry their shaders and schemas and run from any directory.
function(fluidcast_embed target symbol file)
  get_filename_component(_abs "${file}" ABSOLUTE)
  set(_cpp "${CMAKE_CURRENT_BINARY_DIR}/embedded/${symbol}.cpp")
  add_custom_command(
    OUTPUT "${_cpp}"
    COMMAND "${CMAKE_COMMAND}" -DINPUT=${_abs} -DOUTPUT=${_cpp} -DSYMBOL=${symbol}
            -P "${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake"
    DEPENDS "${_abs}" "${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake"
    COMMENT "embedding ${file}"
    VERBATIM)
  target_sources(${target} PRIVATE "${_cpp}")
endfunction()
