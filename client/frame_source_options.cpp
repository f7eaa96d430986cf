#include "frame_source_options.hpp"

#include <spdlog/spdlog.h>

#include "app/token_file.hpp"
#include "render/synthetic_frame_source.hpp"
#include "recording_frame_sources.hpp"
#include "stream_frame_source.hpp"
#include "transport/tls_options.hpp"

namespace fluidcast::client {

void add_frame_source_options(CLI::App& app, FrameSourceOptions& options) {
  app.add_option("--connect", options.connect, "Server to attach to, HOST:PORT");
  app.add_option("--token-file", options.token_file, "File holding the server's access token");
  transport::add_tls_client_options(app, options.tls);
  app.add_option("--synthetic", options.synthetic_balls,
                 "No server: N balls moving on analytic paths in the unit box")
      ->check(CLI::Range(1u, 10'000'000u));
  app.add_option("--synthetic-radius", options.synthetic_radius,
                 "Ball radius of --synthetic (default: ~10 % volume fraction)")
      ->check(CLI::Range(0.0f, 0.5f));
  app.add_flag("--synthetic-q16", options.synthetic_q16, "Encode --synthetic frames as q16");
  app.add_option("--replay", options.replay, "No server: render the frames of a recording (MCAP)")
      ->check(CLI::ExistingFile);
  app.add_option("--record", options.record, "Record every frame received to this MCAP file");
}

namespace {

std::unique_ptr<render::FrameSource> open_input(const FrameSourceOptions& options, std::string& error) {
  const int chosen = (options.synthetic_balls > 0) + !options.connect.empty() + !options.replay.empty();
  if (chosen > 1) {
    error = "choose one frame source: --connect, --replay or --synthetic";
    return nullptr;
  }
  transport::TlsClientConfig tls = options.tls;
  transport::finish_tls_client_options(tls);  // --tls-ca, --tls-insecure, --tls-cert imply --tls
  if ((options.synthetic_balls > 0 || !options.replay.empty()) && tls.enabled) {
    error = "the TLS flags apply to --connect only";
    return nullptr;
  }
  if (!options.replay.empty()) {
    try {
      return std::make_unique<ReplayFrameSource>(options.replay, options.paced_replay);
    } catch (const std::exception& e) {
      error = e.what();
      return nullptr;
    }
  }
  if (options.synthetic_balls > 0) {
    return std::make_unique<render::SyntheticFrameSource>(
        options.synthetic_balls, options.synthetic_radius,
        options.synthetic_q16 ? wire::Encoding::Q16 : wire::Encoding::F32);
  }
  if (options.connect.empty()) {
    error = "no frame source: give --connect HOST:PORT, --replay FILE or --synthetic N";
    return nullptr;
  }
  ClientOptions client;
  client.tls = tls;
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
  client.pick_every = options.pick_every;
  try {
    return std::make_unique<StreamFrameSource>(std::move(client), options.exit_when_gone);
  } catch (const std::exception& e) {  // a TLS file that does not load
    error = e.what();
    return nullptr;
  }
}

}  // namespace

std::unique_ptr<render::FrameSource> open_frame_source(const FrameSourceOptions& options, std::string& error) {
  auto input = open_input(options, error);
  if (!input || options.record.empty()) return input;
  if (!options.replay.empty()) {
    error = "--record with --replay would copy a recording: use fluidcast-rec cut instead";
    return nullptr;
  }
  return std::make_unique<RecordingTap>(std::move(input), options.record);
}

bool all_frames_readable(const render::SourceReport& report, const FrameSourceOptions& options) {
  if (report.frames_unreadable == 0) return true;
  spdlog::error("{}: {} frames could not be read back and were skipped (damaged chunks, named above; "
                "fluidcast-rec recover keeps every whole chunk)", options.replay, report.frames_unreadable);
  return false;
}

}  // namespace fluidcast::client
