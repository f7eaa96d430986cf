fluidcast_test(test_mcap
  SOURCES test_records.cpp test_recording_round_trip.cpp test_damaged_files.cpp
  LIBS fluidcast::mcap
  LABELS mcap)
target_link_libraries(test_mcap PRIVATE zstd::zstd lz4::lz4)
