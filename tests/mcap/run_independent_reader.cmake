# Writes one recording per compression with fluidcast-test-recorder, then reads each with the
# npm MCAP reader (tests/js/read_recording.test.js). Fails when tests/js/node_modules is missing
# (scripts/install-deps runs `npm ci` there).
if(NOT EXISTS "${JS_DIR}/node_modules/@mcap/core")
  message(FATAL_ERROR "tests/js/node_modules is missing: run scripts/install-deps (npm ci in tests/js)")
endif()
file(MAKE_DIRECTORY "${OUT_DIR}")
foreach(compression none lz4 zstd)
  set(_file "${OUT_DIR}/independent_${compression}.mcap")
  execute_process(COMMAND "${RECORDER}" "${_file}" --frames 25 --particles 3000 --chunk-bytes 100000
                          --compression ${compression} --expected "${_file}.json"
                  RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "fluidcast-test-recorder failed for ${compression}: ${_rc}")
  endif()
  execute_process(COMMAND "${NODE}" "${JS_DIR}/read_recording.test.js" "${_file}" "${_file}.json"
                  WORKING_DIRECTORY "${JS_DIR}" RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "the independent reader rejected the ${compression} recording")
  endif()
endforeach()
