add_executable(fuzz_message_parser fuzz_message_parser.cpp)
target_link_libraries(fuzz_message_parser PRIVATE fluidcast::protocol fluidcast::warnings)
target_link_options(fuzz_message_parser PRIVATE -fsanitize=fuzzer,address,undefined)

add_executable(fuzz_recording_reader fuzz_recording_reader.cpp)
target_link_libraries(fuzz_recording_reader PRIVATE fluidcast::mcap fluidcast::protocol fluidcast::warnings)
target_link_options(fuzz_recording_reader PRIVATE -fsanitize=fuzzer,address,undefined)
