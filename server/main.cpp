// fluidcast-server: steps an SPH scene and streams its frames to any number of viewers.
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "app/logging.hpp"
#include "protocol/protocol.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-server: simulates a fluid with SPH and streams the particles over TCP "
               "to fluidcast viewers and headless clients."};
  std::string log_level = "info";
  std::string bind = "127.0.0.1";
  std::uint16_t port = fluidcast::kDefaultPort;
  fluidcast::app::add_log_level_option(app, log_level);
  app.add_option("--bind", bind, "Address to listen on (loopback by default)")->capture_default_str();
  app.add_option("--port", port, "TCP port to listen on")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);
  spdlog::error("the simulation server is not built yet");
  return 2;
}
