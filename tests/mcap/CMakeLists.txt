# Recorder, fluidcast-rec and the independent npm reader: real threads, processes and files.
add_executable(fluidcast-test-recorder recorder_main.cpp)
target_link_libraries(fluidcast-test-recorder PRIVATE fluidcast::recording CLI11::CLI11 fmt::fmt fluidcast::warnings)

fluidcast_test(test_frame_recorder SOURCES test_frame_recorder.cpp LIBS fluidcast::recording LABELS mcap)
fluidcast_test(test_rec_cli SOURCES test_rec_cli.cpp LIBS fluidcast::mcap fluidcast::test_support LABELS mcap)
add_dependencies(test_rec_cli fluidcast-rec fluidcast-test-recorder)

# The independent reader (@mcap/core from npm, see tests/js) reads recordings this project wrote,
# and what `fluidcast-rec recover` and `cut` made of them.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  set(_js "${PROJECT_SOURCE_DIR}/tests/js")
  set(_out "${CMAKE_CURRENT_BINARY_DIR}/js")
  add_test(NAME mcap_independent_reader
    COMMAND "${CMAKE_COMMAND}" -DRECORDER=$<TARGET_FILE:fluidcast-test-recorder> -DREC=$<TARGET_FILE:fluidcast-rec>
            -DNODE=${NODE_EXECUTABLE} -DJS_DIR=${_js} -DOUT_DIR=${_out}
            -P "${CMAKE_CURRENT_SOURCE_DIR}/run_independent_reader.cmake")
  set_tests_properties(mcap_independent_reader PROPERTIES LABELS mcap TIMEOUT 180)
  if(NOT EXISTS "${_js}/node_modules/@mcap/core")
    message(WARNING "tests/js/node_modules is missing: mcap_independent_reader will FAIL until "
                    "scripts/install-deps runs `npm ci` in tests/js")
  endif()
else()
  message(WARNING "node was not found: the independent MCAP reader test (mcap_independent_reader) is NOT "
                  "registered, so no reader outside this project checks the recordings. scripts/install-deps "
                  "installs nodejs and npm.")
endif()
