# fluidcast::gl — RAII wrappers for GL objects and shader programs (GL 4.5 core, DSA).
add_library(fluidcast_gl STATIC program.cpp debug_output.cpp)
add_library(fluidcast::gl ALIAS fluidcast_gl)
target_include_directories(fluidcast_gl PUBLIC "${PROJECT_SOURCE_DIR}/client")
target_link_libraries(fluidcast_gl PUBLIC glad::glad PRIVATE fluidcast::warnings spdlog::spdlog)
