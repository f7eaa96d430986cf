# The server-side programs. Included from server/CMakeLists.txt.
add_executable(fluidcast-server main.cpp)
target_link_libraries(fluidcast-server PRIVATE fluidcast::sources fluidcast::server_net fluidcast::protocol fluidcast::app
  fluidcast::warnings spdlog::spdlog CLI11::CLI11)

add_executable(fluidcast-rec rec_main.cpp)
target_link_libraries(fluidcast-rec PRIVATE fluidcast::recording fluidcast::mcap fluidcast::app fluidcast::warnings
  CLI11::CLI11 spdlog::spdlog fmt::fmt)
