// fluidcast-viewer: attaches to a fluidcast server and renders the stream as metaballs.
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "app/logging.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-viewer: connects to a fluidcast server and draws the particles as "
               "metaballs (marching cubes in a geometry shader)."};
  std::string log_level = "info";
  std::string connect = "127.0.0.1:7878";
  fluidcast::app::add_log_level_option(app, log_level);
  app.add_option("--connect", connect, "Server to attach to, HOST:PORT")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);
  spdlog::error("the renderer is not built yet");
  return 2;
}
