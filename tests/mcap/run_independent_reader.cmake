# Writes one recording per compression with fluidcast-test-recorder, then reads each with the
# npm MCAP reader (tests/js/read_recording.test.js), and so the outputs of `fluidcast-rec recover`
# and `fluidcast-rec cut` (the whole range, recompressed) of each: the same frames, times and
# bytes must come back. Fails when tests/js/node_modules is missing (scripts/install-deps runs
# `npm ci` there).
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
  execute_process(COMMAND "${REC}" recover "${_file}" "${_file}.recovered.mcap" RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "fluidcast-rec recover failed for ${compression}: ${_rc}")
  endif()
  execute_process(COMMAND "${REC}" cut "${_file}" "${_file}.cut.mcap" --compression lz4 --chunk-bytes 50000
                  RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "fluidcast-rec cut failed for ${compression}: ${_rc}")
  endif()
  foreach(_read "${_file}" "${_file}.recovered.mcap" "${_file}.cut.mcap")
    execute_process(COMMAND "${NODE}" "${JS_DIR}/read_recording.test.js" "${_read}" "${_file}.json"
                    WORKING_DIRECTORY "${JS_DIR}" RESULT_VARIABLE _rc)
    if(NOT _rc EQUAL 0)
      message(FATAL_ERROR "the independent reader rejected ${_read}")
    endif()
  endforeach()
endforeach()
