# fluidcast-bench-scene: a scene run for a simulated time per solver and thread count: wall
# seconds per simulated second, steps, solver iterations, density error and the dam-break front.
add_executable(fluidcast-bench-scene bench_scene.cpp)
target_link_libraries(fluidcast-bench-scene PRIVATE fluidcast::sph CLI11::CLI11 nlohmann_json::nlohmann_json fluidcast::warnings)
target_compile_definitions(fluidcast-bench-scene PRIVATE FLUIDCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
