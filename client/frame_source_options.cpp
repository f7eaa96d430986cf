#include "frame_source_options.hpp"

#include "app/token_file.hpp"
#include "render/synthetic_frame_source.hpp"
#include "stream_frame_source.hpp"

namespace fluidcast::client {

void add_frame_source_options(CLI::App& app, FrameSourceOptions& options) {
  app.add_option("--connect", options.connect, "Server to attach to, HOST:PORT");
  app.add_option("--token-file", options.token_file, "File holding the server's access token");
  app.add_option("--synthetic", options.synthetic_balls,
                 "No server: N balls moving on analytic paths in the unit box")
      ->check(CLI::Range(1u, 10'000'000u));
  app.add_option("--synthetic-radius", options.synthetic_radius,
                 "Ball radius of --synthetic (default: ~10 % volume fraction)")
      ->check(CLI::Range(0.0f, 0.5f));
  app.add_flag("--synthetic-q16", options.synthetic_q16, "Encode --synthetic frames as q16");
}

std::unique_ptr<render::FrameSource> open_frame_source(const FrameSourceOptions& options, std::string& error) {
  if (options.synthetic_balls > 0) {
    if (!options.connect.empty()) {
      error = "--synthetic and --connect exclude each other";
      return nullptr;
    }
    return std::make_unique<render::SyntheticFrameSource>(
        options.synthetic_balls, options.synthetic_radius,
        options.synthetic_q16 ? wire::Encoding::Q16 : wire::Encoding::F32);
  }
  if (options.connect.empty()) {
    error = "no frame source: give --connect HOST:PORT or --synthetic N";
    return nullptr;
  }
  ClientOptions client;
  try {
    parse_endpoint(options.connect, client.host, client.port);
    if (!options.token_file.empty()) client.token = app::read_token_file(options.token_file);
  } catch (const std::exception& e) {
    error = "--connect " + std::string(e.what());
    if (!options.token_file.empty() && std::string(e.what()).rfind("token file", 0) == 0) error = e.what();
    return nullptr;
  }
  client.client_name = options.client_name;
  client.reconnect.enabled = options.reconnect;
  return std::make_unique<StreamFrameSource>(std::move(client), options.exit_when_gone);
}

}  // namespace fluidcast::client
