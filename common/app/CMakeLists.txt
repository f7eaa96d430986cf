# fluidcast::app — command-line and logging conventions shared by every program.
add_library(fluidcast_app STATIC logging.cpp stop_signal.cpp token_file.cpp)
add_library(fluidcast::app ALIAS fluidcast_app)
target_include_directories(fluidcast_app PUBLIC "${PROJECT_SOURCE_DIR}/common")
target_link_libraries(fluidcast_app PUBLIC CLI11::CLI11 spdlog::spdlog PRIVATE fluidcast::warnings)
