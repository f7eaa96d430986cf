# End to end: the real programs over loopback TCP and real files, as a user runs them.
fluidcast_test(test_end_to_end
  SOURCES test_live_stream.cpp test_record_replay.cpp test_tls_stream.cpp test_viewer_overlay.cpp
  LIBS fluidcast::test_support fluidcast_client_frame_source fluidcast::client_net fluidcast::mcap fluidcast::protocol PNG::PNG
  LABELS e2e)  # needs an EGL context too (Mesa llvmpipe is enough)
add_dependencies(test_end_to_end fluidcast-server fluidcast-headless fluidcast-viewer fluidcast-rec)
target_compile_definitions(test_end_to_end PRIVATE
  FLUIDCAST_SERVER_EXE="$<TARGET_FILE:fluidcast-server>"
  FLUIDCAST_HEADLESS_EXE="$<TARGET_FILE:fluidcast-headless>"
  FLUIDCAST_VIEWER_EXE="$<TARGET_FILE:fluidcast-viewer>"
  FLUIDCAST_REC_EXE="$<TARGET_FILE:fluidcast-rec>"
  FLUIDCAST_LSAN_SUPP="${PROJECT_SOURCE_DIR}/tests/render/lsan.supp")
