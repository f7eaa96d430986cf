// fluidcast-server: steps a scene and streams its frames to any number of viewers.
#include <asio/io_context.hpp>
#include <asio/post.hpp>
#include <asio/ip/address.hpp>
#include <asio/ip/tcp.hpp>
#include <asio/signal_set.hpp>
#include <asio/steady_timer.hpp>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/logging.hpp"
#include "app/token_file.hpp"
#include "net/auth_token.hpp"
#include "net/broadcaster.hpp"
#include "net/frame_loop.hpp"
#include "net/server_stats.hpp"
#include "net/stream_server.hpp"
#include "net/synthetic_source.hpp"
#include "scene/scene.hpp"
#include "sources/live_source.hpp"
#include "sources/recorder_sink.hpp"
#include "sources/replay_source.hpp"
#include "transport/tls_options.hpp"
#include "protocol/protocol.hpp"

namespace {

using namespace fluidcast;

struct ServerArgs {
  std::string scene = scene::kDefaultSceneName;
  std::string bind = "127.0.0.1";
  std::uint16_t port = kDefaultPort;
  std::string pace = "realtime";
  double duration = 0;
  bool loop = false;
  int threads = 0;
  std::size_t max_clients = 32;
  std::size_t queue_depth = 3;
  bool allow_control = false;
  std::string token_file;
  transport::TlsServerConfig tls;
  bool insecure = false;
  // q16 halves the bytes per frame for 0.0004 particle spacings of error (docs/REPORT.md, 7).
  std::string encoding = "q16";
  std::string stats_json;
  double stats_interval = 5;
  bool strict = false;
  float frame_rate = 60;
  int handshake_timeout_ms = 5000;
  int write_timeout_ms = 5000;
  std::string record;
  // lz4 keeps up with 100k-particle frames at 60 frames/s; zstd did not (docs/performance/record.md).
  std::string record_compression = "lz4";
  std::uint64_t record_chunk_bytes = 4u << 20;
  double record_chunk_seconds = 1.0;
  std::string replay;
  double speed = 1.0;
  double start = 0;
  bool paused = false;
  std::size_t wait_for_clients = 0;
};

// The frame source for --scene: a scene file or built-in scene name runs the SPH simulation;
// "synthetic:N" is the diagnostic source of N particles on analytic paths.
std::unique_ptr<net::FrameSource> make_source(const ServerArgs& args) {
  if (!args.replay.empty())
    return std::make_unique<sources::ReplaySource>(args.replay, sources::ReplayOptions{args.start, args.loop});
  const auto encoding = args.encoding == "q16" ? wire::Encoding::Q16 : wire::Encoding::F32;
  if (const std::size_t synthetic = net::SyntheticSource::parse_scene_name(args.scene); synthetic > 0) {
    net::SyntheticOptions options;
    options.particle_count = synthetic;
    options.frame_rate = args.frame_rate;
    options.encoding = encoding;
    return std::make_unique<net::SyntheticSource>(options);
  }
  auto scene = scene::load_scene(args.scene);
  if (scene.solver == scene::SolverKind::Dfsph && scene.boundary.model == scene::BoundaryModel::BouncingBox)
    spdlog::warn("scene '{}': DFSPH with the bouncing box only: without wall particles the fluid next to "
                 "the walls lacks density and piles up against them (measured on 'drop': 0.47 % density "
                 "error, a million wall clamps per simulated second); use \"boundary\": {{ \"model\": "
                 "\"boundary_particles\" }}",
                 scene.name);
  return std::make_unique<sources::LiveSource>(std::move(scene), sources::LiveSourceOptions{encoding, args.threads == 0 ? sph::Solver::kAdaptiveThreads : args.threads, args.strict});
}

bool is_loopback(const std::string& bind) {
  std::error_code ec;
  const auto address = asio::ip::make_address(bind, ec);
  return !ec && address.is_loopback();
}

/// The IP address --bind names: as given when it is one, else what the host name resolves to (an
/// IPv4 address first). Says which fault holds: not an address (digits and dots, or a colon, that
/// do not parse), or a name that cannot be resolved.
std::string bind_address(const std::string& bind) {
  std::error_code ec;
  (void)asio::ip::make_address(bind, ec);
  if (!ec) return bind;
  const bool looks_numeric = bind.find(':') != std::string::npos ||
                             (!bind.empty() && bind.find_first_not_of("0123456789.") == std::string::npos);
  if (looks_numeric)
    throw std::runtime_error(fmt::format(
        "--bind {}: not an IP address (IPv4 is four numbers 0-255 with dots, e.g. 127.0.0.1; IPv6 e.g. ::1)", bind));
  asio::io_context io;
  asio::ip::tcp::resolver resolver(io);
  const auto results = resolver.resolve(bind, "", ec);
  if (ec || results.empty())
    throw std::runtime_error(fmt::format("--bind {}: not an IP address, and it cannot be resolved as a host name ({})",
                                         bind, ec ? ec.message() : "no address"));
  for (const auto& r : results)
    if (r.endpoint().address().is_v4()) return r.endpoint().address().to_string();
  return results.begin()->endpoint().address().to_string();
}

int run(const ServerArgs& given) {
  ServerArgs args = given;
  args.bind = bind_address(given.bind);
  if (args.bind != given.bind) spdlog::info("--bind {}: {}", given.bind, args.bind);
  if (!(args.frame_rate > 0)) throw std::runtime_error("--frame-rate must be > 0");
  if (args.max_clients == 0) throw std::runtime_error("--max-clients must be >= 1");
  if (args.wait_for_clients > args.max_clients)
    throw std::runtime_error(fmt::format("--wait-for-clients {} can never be met with --max-clients {}",
                                         args.wait_for_clients, args.max_clients));
  if (args.queue_depth == 0) throw std::runtime_error("--queue-depth must be >= 1");
  std::string token;
  if (!args.token_file.empty()) token = app::read_token_file(args.token_file);
  // Off the machine, the token must not cross the network in clear text, and someone must be
  // asked who they are: TLS, and a token or client certificates.
  const bool authenticated = !token.empty() || !args.tls.client_ca_file.empty();
  if (!is_loopback(args.bind) && !args.insecure && (!args.tls.enabled() || !authenticated)) {
    const std::string missing = !args.tls.enabled() && !authenticated ? "neither TLS nor a token"
                                : !args.tls.enabled()                  ? "no TLS (the token would cross the network in clear text)"
                                                                       : "no token (anyone who can reach it could connect)";
    throw std::runtime_error(fmt::format(
        "--bind {} is not a loopback address, and the server has {}. Three ways forward:\n"
        "  1. encrypt and authenticate: --tls-cert FILE --tls-key FILE and --token-file FILE (or\n"
        "     --tls-client-ca FILE for client certificates); scripts/make-test-cert DIR makes a\n"
        "     throw-away CA and certificates to try it;\n"
        "  2. stay on loopback (the default) and reach it through a tunnel, e.g.\n"
        "     ssh -L {}:127.0.0.1:{} this-host;\n"
        "  3. on a network you trust completely, accept the risk with --insecure.",
        args.bind, missing, args.port, args.port));
  }

  auto source = make_source(args);
  net::Broadcaster broadcaster(source->scene_info());
  std::shared_ptr<sources::RecorderSink> recorder;
  if (!args.record.empty()) {
    RecorderOptions options;
    options.compression = args.record_compression == "none"  ? mcap::Compression::none
                          : args.record_compression == "lz4" ? mcap::Compression::lz4
                                                             : mcap::Compression::zstd;
    options.chunk_target_bytes = args.record_chunk_bytes;
    options.chunk_seconds = args.record_chunk_seconds;
    recorder = std::make_shared<sources::RecorderSink>(args.record, broadcaster.scene_info(), options);
    broadcaster.add_lossless(recorder);
    spdlog::info("recording every frame to {} ({})", args.record, args.record_compression);
  }
  net::FrameLoopOptions loop_options;
  loop_options.speed = args.speed;
  loop_options.start_paused = args.paused;
  loop_options.pacing = args.pace == "max" ? net::Pacing::max : net::Pacing::realtime;
  loop_options.duration = args.duration;
  loop_options.loop = args.loop;
  loop_options.wait_for_clients = args.wait_for_clients;
  net::FrameLoop loop(*source, broadcaster, loop_options);

  asio::io_context io(1);
  // Before the address is printed: a SIGTERM sent as soon as it appears is a clean shutdown too
  // (the set queues signals until the wait below).
  asio::signal_set signals(io, SIGINT, SIGTERM);
  net::StreamServerOptions server_options;
  server_options.bind_address = args.bind;
  server_options.port = args.port;
  server_options.max_clients = args.max_clients;
  server_options.session.queue_depth = args.queue_depth;
  server_options.session.token = token;
  server_options.tls = args.tls;
  server_options.session.handshake_timeout = std::chrono::milliseconds(args.handshake_timeout_ms);
  server_options.session.write_timeout = std::chrono::milliseconds(args.write_timeout_ms);
  net::StreamServer server(io, broadcaster, server_options,
                           args.allow_control ? loop.control_handler() : net::ControlHandler{});
  server.start();
  net::ServerStats stats(loop, server, args.stats_json, source.get());

  const auto scene = broadcaster.scene_info();
  const std::string address =
      args.bind.find(':') != std::string::npos ? "[" + args.bind + "]" : args.bind;
  fmt::print("fluidcast-server: scene '{}', {} particles, {} frames/s, encoding {}\n",
             scene.scene_name, scene.particle_count, scene.frame_rate, args.encoding);
  const bool client_certificates = !args.tls.client_ca_file.empty();
  std::string mode = args.tls.enabled() ? "TLS" : "plain TCP";
  std::string attach;
  if (args.tls.enabled()) attach += " --tls --tls-ca CA.pem";
  if (client_certificates) {
    mode += ", client certificates required";
    attach += " --tls-cert CLIENT.pem --tls-key CLIENT.key";
  }
  if (args.allow_control) mode += ", control allowed";
  if (!args.token_file.empty()) attach += " --token-file " + args.token_file;
  fmt::print("listening on {}:{} ({})\n", address, server.port(), mode);
  fmt::print("attach a viewer: fluidcast-viewer --connect {}:{}{}\n", address, server.port(), attach);
  std::fflush(stdout);

  // Shutdown: stop accepting, Bye to everyone, close within 2 s.
  asio::steady_timer shutdown_timer(io);
  bool shutting_down = false;
  auto shutdown_deadline = std::chrono::steady_clock::now();
  std::function<void()> poll_sessions = [&] {
    if (server.sessions().empty() || std::chrono::steady_clock::now() >= shutdown_deadline) {
      io.stop();
      return;
    }
    shutdown_timer.expires_after(std::chrono::milliseconds(10));
    shutdown_timer.async_wait([&](const std::error_code&) { poll_sessions(); });
  };
  auto begin_shutdown = [&](const std::string& reason) {
    if (shutting_down) return;
    shutting_down = true;
    spdlog::info("shutting down: {}", reason);
    loop.stop();
    server.shutdown(reason);
    shutdown_deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
    poll_sessions();
  };
  signals.async_wait([&](const std::error_code& ec, int signal) {
    if (!ec) begin_shutdown(signal == SIGINT ? "server interrupted (SIGINT)" : "server terminated (SIGTERM)");
  });
  loop.on_finished([&] {
    asio::post(io, [&] {
      const std::string failure = loop.failure();
      begin_shutdown(failure.empty() ? "the scene is over" : "the simulation stopped: " + failure);
    });
  });

  asio::steady_timer stats_timer(io);
  std::function<void()> schedule_stats = [&] {
    stats_timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(args.stats_interval)));
    stats_timer.async_wait([&](const std::error_code& ec) {
      if (ec || shutting_down) return;
      stats.report();
      schedule_stats();
    });
  };
  schedule_stats();

  loop.start();
  io.run();
  loop.stop();
  stats.report();
  if (recorder) {
    recorder->close();
    const RecorderStats r = recorder->stats();
    spdlog::info("recorded {} frames to {} ({:.1f} MB, {} chunks); back-pressure: {} waits, {:.1f} ms in all",
                 r.frames_written, args.record, static_cast<double>(r.file_bytes) / 1e6, r.chunks,
                 r.pushes_waited, std::chrono::duration<double, std::milli>(r.total_wait).count());
  }
  if (const std::string failure = loop.failure(); !failure.empty()) {
    spdlog::error("{}", failure);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-server: simulates a fluid with SPH and streams the particles over TCP "
               "to fluidcast viewers and headless clients."};
  ServerArgs args;
  std::string log_level = "info";
  fluidcast::app::add_log_level_option(app, log_level);
  app.add_option("--scene", args.scene, "Scene file or built-in name (synthetic:N = test source)")
      ->capture_default_str();
  app.add_option("--bind", args.bind, "Address to listen on (loopback by default)")->capture_default_str();
  app.add_option("--port", args.port, "TCP port to listen on (0 = any free port)")
      ->check([](const std::string& text) -> std::string {
        // Before CLI11's conversion, whose "Could not convert" says nothing of the range.
        char* end = nullptr;
        const long value = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || value < 0 || value > 65535)
          return "'" + text + "': port must be 0..65535 (0 = any free port)";
        return "";
      })
      ->capture_default_str();
  app.add_option("--pace", args.pace, "Frame pacing: realtime or max")
      ->check(CLI::IsMember({"realtime", "max"}))
      ->capture_default_str();
  app.add_option("--duration", args.duration, "Simulated seconds to run, 0 = forever")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--loop", args.loop, "Restart the scene when --duration is over, or a replay at its end");
  app.add_option("--threads", args.threads,
                 "Solver threads; 0 (the default) adapts: it starts with one thread, tries more within its first "
                 "second and again every 10 s of frames (more rarely while they lose), and keeps the faster (a "
                 "busy machine, or a viewer rendering on the same cores, makes fewer faster); a trial of more "
                 "threads waits while no core is idle for them (/proc/stat); the stats line says which")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-clients", args.max_clients, "Most clients at once")->capture_default_str();
  app.add_option("--queue-depth", args.queue_depth, "Frames queued per client before the oldest is dropped")
      ->capture_default_str();
  app.add_flag("--allow-control", args.allow_control, "Let clients pause, resume, step and reset");
  app.add_option("--token-file", args.token_file, "File whose first line is the token clients must send");
  fluidcast::transport::add_tls_server_options(app, args.tls);
  app.add_flag("--insecure", args.insecure, "Allow a non-loopback --bind without TLS or without a token");
  app.add_option("--encoding", args.encoding, "Particle encoding: f32 or q16")
      ->check(CLI::IsMember({"f32", "q16"}))
      ->capture_default_str();
  app.add_option("--stats-json", args.stats_json, "Append each stats line as JSON to this file");
  app.add_option("--stats-interval", args.stats_interval, "Seconds between stats lines")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--frame-rate", args.frame_rate, "Frames per simulated second (synthetic scenes)")
      ->capture_default_str();
  app.add_option("--handshake-timeout-ms", args.handshake_timeout_ms, "Time a client has to send Hello")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--write-timeout-ms", args.write_timeout_ms,
                 "Time one write may take before a client that stopped reading is dropped")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  auto* record = app.add_option("--record", args.record,
                                 "Record every frame the simulation emits to this MCAP file (lossless)");
  app.add_option("--record-compression", args.record_compression, "Recording chunk compression")
      ->check(CLI::IsMember({"none", "lz4", "zstd"}))
      ->capture_default_str();
  app.add_option("--record-chunk-bytes", args.record_chunk_bytes,
                 "Recording chunk size target: a crash loses at most one chunk")
      ->check(CLI::Range(std::uint64_t{1024}, std::uint64_t{1} << 30))
      ->capture_default_str();
  app.add_option("--record-chunk-seconds", args.record_chunk_seconds,
                 "Also finish a recording chunk once it holds this many simulated seconds, so that a crash "
                 "loses at most that much (0 = by size only)")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  auto* replay = app.add_option("--replay", args.replay, "Stream a recording instead of simulating")
                     ->check(CLI::ExistingFile);
  replay->excludes(record);
  app.add_option("--speed", args.speed, "Replay (or simulation) pacing speed-up, e.g. 0.5 or 2")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--start", args.start, "Replays: simulated time to start at, s")->check(CLI::NonNegativeNumber);
  app.add_flag("--paused", args.paused, "Start paused (a Control step or resume starts it)");
  app.add_option("--wait-for-clients", args.wait_for_clients,
                 "Hold the first step until N clients have joined (each gets the initial frame), so that what they "
                 "render or record starts at t = 0; 0 = start at once")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1024}))
      ->capture_default_str();
  app.add_flag("--strict", args.strict,
               "Stop with an error at the first frame where the solver had to repair something (a speed "
               "cut to the limit, a NaN, a position put back into the domain) or a DFSPH solve stopped at its "
               "iteration limit; without it such frames are counted, warned about and marked on the wire");
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);
  try {
    return run(args);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
