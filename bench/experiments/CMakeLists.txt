# fluidcast-bench-experiments: the speed-versus-error experiments of docs/REPORT.md, one
# subcommand each, run through the real solver, CPU marching cubes, encoders and recorder.
add_executable(fluidcast-bench-experiments
  main.cpp result_table.cpp sph_experiments.cpp surface_experiments.cpp encoding_experiments.cpp)
target_link_libraries(fluidcast-bench-experiments PRIVATE
  fluidcast::sph fluidcast::scene fluidcast::surface fluidcast::mcap fluidcast::protocol
  OpenMP::OpenMP_CXX CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt fluidcast::warnings)
