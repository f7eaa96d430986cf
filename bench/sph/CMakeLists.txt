# fluidcast-bench-sph: WCSPH step cost per particle, thread scaling, grid versus brute force.
add_executable(fluidcast-bench-sph bench_sph.cpp)
target_link_libraries(fluidcast-bench-sph PRIVATE fluidcast::sph CLI11::CLI11 nlohmann_json::nlohmann_json fluidcast::warnings)
