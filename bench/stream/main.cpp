// fluidcast-bench-stream: what streaming costs. Encoding time and bytes per frame (f32, q16)
// with the q16 position error; then an in-process server with N loopback clients: frames/s
// delivered, MB/s, latency median and p99, drops, and the simulation rate against no clients.
// With --scene the source is the real SPH solver on that scene, unpaced, and every client
// decodes every frame it receives (without rendering): the slowdown a user of the server sees.
// With --compare-tls DIR (a scripts/make-test-cert folder): the same stream over plain TCP and
// over TLS, alternating, with the server's CPU per frame (encoding + the I/O thread's sending
// and encrypting) and the whole process's (clients' decryption included).
#include <algorithm>
#include <asio/executor_work_guard.hpp>
#include <asio/io_context.hpp>
#include <chrono>
#include <ctime>
#include <pthread.h>
#include <cmath>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "net/broadcaster.hpp"
#include "net/frame_loop.hpp"
#include "net/stream_client.hpp"
#include "net/stream_server.hpp"
#include "net/synthetic_source.hpp"
#include "transport/tls_context.hpp"
#include "protocol/message_parser.hpp"
#include "scene/scene.hpp"
#include "sources/live_source.hpp"

namespace {

using namespace fluidcast;
using namespace std::chrono_literals;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  return v[i];
}

struct EncodeResult {
  std::string encoding;
  double encode_ms_median = 0;
  std::size_t bytes_per_frame = 0;
  double max_position_error = 0;
};

EncodeResult measure_encoding(std::size_t particles, wire::Encoding encoding, int frames) {
  net::SyntheticSource source({particles, 30.0f, 0.01f, encoding});
  std::vector<double> ms;
  EncodeResult r;
  r.encoding = encoding == wire::Encoding::Q16 ? "q16" : "f32";
  std::vector<wire::Particle> decoded;
  for (int i = 0; i < frames; ++i) {
    const auto f = source.next_frame({static_cast<std::uint64_t>(i + 1), false});
    ms.push_back(f.encode_seconds * 1e3);
    r.bytes_per_frame = f.plain->size();
    if (i == 0) {
      decode_particles(*message_root(f.plain->bytes())->payload_as_Frame(), decoded);
      for (std::size_t p = 0; p < decoded.size(); ++p) {
        const Vec3f exact = net::SyntheticSource::position(p, f.sim_time);
        r.max_position_error = std::max({r.max_position_error, std::abs(double(decoded[p].x()) - exact.x),
                                         std::abs(double(decoded[p].y()) - exact.y),
                                         std::abs(double(decoded[p].z()) - exact.z)});
      }
    }
  }
  r.encode_ms_median = quantile(ms, 0.5);
  return r;
}

struct StreamResult {
  std::string encoding;
  std::string pace;
  std::size_t clients = 0;
  double seconds = 0;
  double steps_per_second = 0;
  double real_time_factor = 0;
  double delivered_fps_per_client = 0;
  double delivered_fraction = 0;
  double megabytes_per_second = 0;
  double latency_median_ms = 0;
  double latency_p99_ms = 0;
  std::uint64_t drops = 0;
  bool tls = false;
  /// Per frame produced: encoding (frame-loop thread), the server I/O thread's CPU (writes, and
  /// encryption under TLS), and the CPU of the whole process (clients included).
  double encode_ms_per_frame = 0;
  double send_cpu_ms_per_frame = 0;
  double process_cpu_ms_per_frame = 0;
  /// The first client's transport ("TLSv1.3, TLS_AES_128_GCM_SHA256"), and the bytes each frame
  /// put on each client's stream (before encryption).
  std::string transport;
  double bytes_per_client_frame = 0;
};

double cpu_seconds(clockid_t clock) {
  timespec t{};
  if (clock_gettime(clock, &t) != 0) return 0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// CPU time of another thread of this process (the server's I/O thread).
double thread_cpu_seconds(std::thread& thread) {
  clockid_t clock{};
  return pthread_getcpuclockid(thread.native_handle(), &clock) == 0 ? cpu_seconds(clock) : 0;
}

/// The solver's frames timed with --scene: the same simulated work in every row (a CFL step
/// makes a frame's cost depend on where the flow is), after a warm-up.
struct SolverFrames {
  std::uint64_t warmup = 30, measured = 120;
};

/// `scene` empty: the synthetic source for `seconds`; else the live solver on that scene with
/// `threads`, timed over `frames`.
/// `tls_dir` non-empty: TLS with that folder's server.pem/.key, the clients trusting its ca.pem.
StreamResult measure_stream(std::size_t particles, float frame_rate, wire::Encoding encoding,
                            net::Pacing pacing, std::size_t clients, double seconds,
                            const std::string& scene = "", int threads = 0, SolverFrames frames = {},
                            const std::string& tls_dir = "") {
  std::unique_ptr<net::FrameSource> owned;
  double duration = 0;
  if (scene.empty()) {
    owned = std::make_unique<net::SyntheticSource>(net::SyntheticOptions{particles, frame_rate, 0.01f, encoding});
  } else {
    const auto s = scene::load_scene(scene);
    duration = static_cast<double>(frames.warmup + frames.measured) / s.frame_rate;
    owned = std::make_unique<sources::LiveSource>(s, sources::LiveSourceOptions{encoding, threads});
  }
  net::FrameSource& source = *owned;
  net::Broadcaster broadcaster(source.scene_info());
  net::FrameLoop loop(source, broadcaster, {pacing, duration, false, false});
  asio::io_context io(1);
  net::StreamServerOptions options;
  options.port = 0;
  options.max_clients = 64;
  if (!tls_dir.empty()) {
    options.tls.cert_file = tls_dir + "/server.pem";
    options.tls.key_file = tls_dir + "/server.key";
  }
  net::StreamServer server(io, broadcaster, options, {});
  server.start();
  std::thread io_thread([&] {
    auto work = asio::make_work_guard(io);
    io.run();
  });
  std::vector<std::unique_ptr<client::StreamClient>> streams;
  for (std::size_t i = 0; i < clients; ++i) {
    client::ClientOptions o;
    o.port = server.port();
    o.client_name = fmt::format("bench-{}", i);
    o.latency_samples = 100000;
    if (!tls_dir.empty()) {
      o.tls.enabled = true;
      o.tls.ca_file = tls_dir + "/ca.pem";
    }
    streams.push_back(std::make_unique<client::StreamClient>(o));
    if (!scene.empty()) {
      // Each client decodes every frame on its I/O thread, as a viewer's upload would.
      streams.back()->set_frame_tap([decoded = std::vector<wire::Particle>()](const client::ReceivedFrame& f,
                                                                               const SceneInfoData&) mutable {
        if (const auto* frame = f.frame()) decode_particles(*frame, decoded);
      });
    }
    streams.back()->start();
  }
  for (auto& s : streams) s->wait_for_state(client::ClientState::streaming, 10s);
  loop.start();
  if (scene.empty()) {
    std::this_thread::sleep_for(300ms);  // warm-up: late-joiner frame, socket buffers
  } else {
    while (loop.counters().frames < frames.warmup) std::this_thread::sleep_for(200us);
  }
  const auto loop0 = loop.counters();
  const auto server0 = server.counters();
  std::vector<client::ClientStats> before;
  for (auto& s : streams) before.push_back(s->stats());
  const double io_cpu0 = thread_cpu_seconds(io_thread), process_cpu0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
  const auto t0 = std::chrono::steady_clock::now();
  if (scene.empty()) {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  } else {
    while (!loop.counters().finished) std::this_thread::sleep_for(200us);
    std::this_thread::sleep_for(50ms);  // the last frames reach the clients
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double io_cpu1 = thread_cpu_seconds(io_thread), process_cpu1 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
  const auto loop1 = loop.counters();
  const auto server1 = server.counters();

  StreamResult r;
  r.tls = !tls_dir.empty();
  if (const auto produced = static_cast<double>(loop1.frames - loop0.frames); produced > 0) {
    r.encode_ms_per_frame = 1e3 * (loop1.encode_seconds - loop0.encode_seconds) / produced;
    r.send_cpu_ms_per_frame = 1e3 * (io_cpu1 - io_cpu0) / produced;
    r.process_cpu_ms_per_frame = 1e3 * (process_cpu1 - process_cpu0) / produced;
    if (clients > 0)
      r.bytes_per_client_frame =
          static_cast<double>(server1.bytes_sent - server0.bytes_sent) / produced / static_cast<double>(clients);
  }
  if (!streams.empty()) r.transport = streams.front()->stats().transport;
  r.encoding = encoding == wire::Encoding::Q16 ? "q16" : "f32";
  r.pace = pacing == net::Pacing::max ? "max" : "realtime";
  r.clients = clients;
  r.seconds = wall;
  r.steps_per_second = static_cast<double>(loop1.frames - loop0.frames) / wall;
  r.real_time_factor = (loop1.sim_advanced - loop0.sim_advanced) / wall;
  r.megabytes_per_second = static_cast<double>(server1.bytes_sent - server0.bytes_sent) / wall / 1e6;
  r.drops = server1.frames_dropped - server0.frames_dropped;
  std::vector<double> latencies;
  double delivered = 0;
  for (std::size_t i = 0; i < streams.size(); ++i) {
    const auto s = streams[i]->stats();
    delivered += static_cast<double>(s.frames_received - before[i].frames_received);
    const auto fresh = s.frames_received - before[i].frames_received;
    const auto n = std::min<std::size_t>(s.recent_latency_ms.size(), fresh);
    latencies.insert(latencies.end(), s.recent_latency_ms.end() - static_cast<std::ptrdiff_t>(n),
                     s.recent_latency_ms.end());
  }
  if (clients > 0) {
    r.delivered_fps_per_client = delivered / static_cast<double>(clients) / wall;
    r.delivered_fraction = r.steps_per_second > 0 ? r.delivered_fps_per_client / r.steps_per_second : 0;
  }
  r.latency_median_ms = quantile(latencies, 0.5);
  r.latency_p99_ms = quantile(latencies, 0.99);
  for (auto& s : streams) s->stop();
  loop.stop();
  io.stop();
  io_thread.join();
  return r;
}

std::vector<std::size_t> parse_list(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(static_cast<std::size_t>(std::stoul(item)));
  return out;
}

/// Plain TCP against TLS on the same q16 stream: rows per client count and transport, the median
/// of `repeat` alternating rounds (by server CPU per frame), and the TLS/plain ratio.
int compare_transports(std::size_t particles, float frame_rate, const std::vector<std::size_t>& counts,
                       double seconds, int repeat, const std::string& tls_dir, bool json) {
  struct Row {
    std::size_t clients;
    StreamResult plain, tls;
    /// The negotiated cipher alone on the same bytes, every client's frame (ms per frame).
    double floor_ms = 0;
    std::string cipher;
  };
  std::vector<Row> rows;
  const auto server_cpu = [](const StreamResult& r) { return r.encode_ms_per_frame + r.send_cpu_ms_per_frame; };
  try {
    for (const auto n : counts) {
      std::vector<StreamResult> plain, tls;
      for (int round = 0; round < repeat; ++round) {
        plain.push_back(measure_stream(particles, frame_rate, wire::Encoding::Q16, net::Pacing::realtime, n, seconds));
        tls.push_back(measure_stream(particles, frame_rate, wire::Encoding::Q16, net::Pacing::realtime, n, seconds, "",
                                     0, {}, tls_dir));
      }
      const auto median = [&](std::vector<StreamResult> v) {
        std::sort(v.begin(), v.end(), [&](const auto& a, const auto& b) { return server_cpu(a) < server_cpu(b); });
        return v[v.size() / 2];
      };
      Row row{n, median(plain), median(tls), 0.0, {}};
      // The floor: the negotiated AEAD sealing each client's frame, in this process, now.
      const auto comma = row.tls.transport.find(", ");
      row.cipher = comma == std::string::npos ? row.tls.transport : row.tls.transport.substr(comma + 2);
      const auto frame_bytes = static_cast<std::size_t>(row.tls.bytes_per_client_frame);
      row.floor_ms = 1e3 * static_cast<double>(n) * transport::aead_seconds(row.cipher, frame_bytes, 5);
      rows.push_back(row);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "--compare-tls {}: {}\n", tls_dir, e.what());
    return 2;
  }
  const auto ratio = [&](const Row& r) {
    return server_cpu(r.plain) > 0 ? server_cpu(r.tls) / server_cpu(r.plain) : 0.0;
  };
  // The target's measure: TLS against plain plus the cipher's own cost.
  const auto over_floor = [&](const Row& r) {
    const double base = server_cpu(r.plain) + r.floor_ms;
    return base > 0 ? server_cpu(r.tls) / base : 0.0;
  };
  if (json) {
    nlohmann::json j;
    j["particles"] = particles;
    j["frame_rate"] = frame_rate;
    j["encoding"] = "q16";
    j["repeat"] = repeat;
    for (const auto& r : rows)
      for (const auto* s : {&r.plain, &r.tls})
        j["streams"].push_back({{"transport", s->tls ? "tls" : "plain"}, {"clients", r.clients},
                                {"steps_per_second", s->steps_per_second},
                                {"delivered_fraction", s->delivered_fraction},
                                {"megabytes_per_second", s->megabytes_per_second},
                                {"encode_ms_per_frame", s->encode_ms_per_frame},
                                {"send_cpu_ms_per_frame", s->send_cpu_ms_per_frame},
                                {"server_cpu_ms_per_frame", server_cpu(*s)},
                                {"process_cpu_ms_per_frame", s->process_cpu_ms_per_frame},
                                {"latency_median_ms", s->latency_median_ms},
                                {"tls_over_plain_server_cpu", s->tls ? ratio(r) : 1.0},
                                {"transport", s->transport},
                                {"bytes_per_client_frame", s->bytes_per_client_frame},
                                {"cipher_floor_ms_per_frame", s->tls ? r.floor_ms : 0.0},
                                {"tls_over_plain_plus_floor", s->tls ? over_floor(r) : 1.0}});
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("plain TCP against TLS: {} particles, q16, {} frames/s target, {} s per row, median of {} alternating "
             "rounds\nserver CPU = encoding + the server I/O thread (writes; TLS: encryption); process CPU includes "
             "the clients' reading (and decryption)\n",
             particles, frame_rate, seconds, repeat);
  fmt::print("floor = the negotiated AEAD alone sealing every client's frame in 16 KB records (EVP, this process, "
             "after the row's runs); the target is TLS <= 1.15 x (plain + floor)\n");
  fmt::print("{:<6} {:>7} {:>9} {:>8} {:>9} {:>10} {:>11} {:>13} {:>11} {:>12} {:>10} {:>30} {:>9} {:>12}\n", "trans",
             "clients", "frames/s", "deliv %", "MB/s", "encode ms", "send cpu ms", "send/client ms", "server ms",
             "process ms", "TLS/plain", "cipher", "floor ms", "TLS/(pl+fl)");
  for (const auto& r : rows)
    for (const auto* s : {&r.plain, &r.tls})
      fmt::print("{:<6} {:>7} {:>9.1f} {:>8.1f} {:>9.1f} {:>10.3f} {:>11.3f} {:>13.3f} {:>11.3f} {:>12.3f} {:>10} {:>30} "
                 "{:>9} {:>12}\n",
                 s->tls ? "tls" : "plain", r.clients, s->steps_per_second, 100 * s->delivered_fraction,
                 s->megabytes_per_second, s->encode_ms_per_frame, s->send_cpu_ms_per_frame,
                 r.clients > 0 ? s->send_cpu_ms_per_frame / static_cast<double>(r.clients) : 0.0, server_cpu(*s),
                 s->process_cpu_ms_per_frame, s->tls ? fmt::format("{:.2f}x", ratio(r)) : std::string("1"),
                 s->tls ? r.cipher : std::string(), s->tls ? fmt::format("{:.3f}", r.floor_ms) : std::string(),
                 s->tls ? fmt::format("{:.2f}x", over_floor(r)) : std::string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-bench-stream: encoding cost and loopback streaming to N clients"};
  std::size_t particles = 100000;
  double seconds = 3;
  float frame_rate = 30;
  std::string client_list = "1,4,8,16";
  bool json = false;
  bool skip_max = false;
  std::string scene;
  int threads = 0;
  std::string encoding_name = "q16";
  SolverFrames solver_frames;
  int repeat = 1;
  app.add_option("--particles", particles, "Particles per frame")->capture_default_str();
  app.add_option("--seconds", seconds, "Measured seconds per scenario")->capture_default_str();
  app.add_option("--frame-rate", frame_rate, "Frames per second (real-time pacing)")->capture_default_str();
  app.add_option("--clients", client_list, "Comma-separated client counts")->capture_default_str();
  app.add_flag("--json", json, "Print the figures as JSON");
  app.add_flag("--no-max-pace", skip_max, "Skip the as-fast-as-possible slowdown runs");
  app.add_option("--scene", scene,
                 "Measure the real solver on this scene (built-in name or file) unpaced, with 0 and each "
                 "--clients count of clients decoding every frame, instead of the synthetic source");
  app.add_option("--threads", threads, "Solver threads with --scene (0 = all cores)")->capture_default_str();
  app.add_option("--warmup-frames", solver_frames.warmup, "Frames run before the clock starts (--scene)")
      ->capture_default_str();
  app.add_option("--measured-frames", solver_frames.measured, "Frames timed per row (--scene)")->capture_default_str();
  app.add_option("--repeat", repeat, "Alternating rounds per row with --scene (median reported)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--encoding", encoding_name, "Wire encoding with --scene: f32 or q16")
      ->check(CLI::IsMember({"f32", "q16"}))
      ->capture_default_str();
  std::string compare_tls;
  app.add_option("--compare-tls", compare_tls,
                 "Only compare plain TCP with TLS (q16, real-time pacing, each --clients count, --repeat "
                 "alternating rounds), with this scripts/make-test-cert folder's certificates")
      ->check(CLI::ExistingDirectory);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  std::vector<std::size_t> counts;
  try {
    counts = parse_list(client_list);
  } catch (const std::exception&) {
    fmt::print(stderr, "--clients '{}': expected numbers separated by commas\n", client_list);
    return 2;
  }

  if (!compare_tls.empty()) return compare_transports(particles, frame_rate, counts, seconds, repeat, compare_tls, json);

  if (!scene.empty()) {
    const auto encoding = encoding_name == "f32" ? wire::Encoding::F32 : wire::Encoding::Q16;
    std::vector<std::size_t> all{0};
    all.insert(all.end(), counts.begin(), counts.end());
    std::vector<std::vector<StreamResult>> runs(all.size());
    try {
      // Alternating rounds: the machine's drift falls on every row alike; the median run is kept.
      for (int r = 0; r < repeat; ++r)
        for (std::size_t k = 0; k < all.size(); ++k)
          runs[k].push_back(measure_stream(0, 0, encoding, net::Pacing::max, all[k], seconds, scene, threads,
                                           solver_frames));
    } catch (const std::exception& e) {
      fmt::print(stderr, "--scene {}: {}\n", scene, e.what());
      return 2;
    }
    std::vector<StreamResult> rows;
    for (auto& v : runs) {
      std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.steps_per_second < b.steps_per_second; });
      rows.push_back(v[v.size() / 2]);
    }
    const double base = rows.front().steps_per_second;
    const auto slowdown = [&](const StreamResult& s) { return base > 0 ? 1.0 - s.steps_per_second / base : 0.0; };
    if (json) {
      nlohmann::json j;
      j["scene"] = scene;
      j["threads"] = threads;
      j["encoding"] = encoding_name;
      for (const auto& s : rows)
        j["streams"].push_back({{"clients", s.clients}, {"seconds", s.seconds}, {"steps_per_second", s.steps_per_second},
                                {"slowdown", slowdown(s)}, {"delivered_fraction", s.delivered_fraction},
                                {"megabytes_per_second", s.megabytes_per_second},
                                {"latency_median_ms", s.latency_median_ms}, {"drops", s.drops}});
      fmt::print("{}\n", j.dump(2));
      return 0;
    }
    fmt::print("the solver on scene {} unpaced, {} encoding, {} solver threads, frames {}..{} timed, median of {} "
               "alternating rounds; every client decodes every frame it receives\n",
               scene, encoding_name, threads, solver_frames.warmup + 1, solver_frames.warmup + solver_frames.measured,
               repeat);
    fmt::print("{:>7} {:>9} {:>9} {:>9} {:>9} {:>10} {:>7}\n", "clients", "frames/s", "slowdown", "deliv %", "MB/s",
               "lat med ms", "drops");
    for (const auto& s : rows)
      fmt::print("{:>7} {:>9.2f} {:>8.1f}% {:>9.1f} {:>9.1f} {:>10.2f} {:>7}\n", s.clients, s.steps_per_second,
                 100 * slowdown(s), 100 * s.delivered_fraction, s.megabytes_per_second, s.latency_median_ms, s.drops);
    return 0;
  }

  std::vector<EncodeResult> encodes{measure_encoding(particles, wire::Encoding::F32, 40),
                                    measure_encoding(particles, wire::Encoding::Q16, 40)};
  std::vector<StreamResult> streams;
  for (const auto encoding : {wire::Encoding::F32, wire::Encoding::Q16}) {
    streams.push_back(measure_stream(particles, frame_rate, encoding, net::Pacing::realtime, 0, seconds));
    for (const auto n : counts)
      streams.push_back(measure_stream(particles, frame_rate, encoding, net::Pacing::realtime, n, seconds));
  }
  if (!skip_max) {
    streams.push_back(measure_stream(particles, frame_rate, wire::Encoding::F32, net::Pacing::max, 0, seconds));
    for (const auto n : counts)
      streams.push_back(measure_stream(particles, frame_rate, wire::Encoding::F32, net::Pacing::max, n, seconds));
  }

  if (json) {
    nlohmann::json j;
    j["particles"] = particles;
    j["frame_rate"] = frame_rate;
    for (const auto& e : encodes)
      j["encoding"].push_back({{"encoding", e.encoding}, {"encode_ms_median", e.encode_ms_median},
                               {"bytes_per_frame", e.bytes_per_frame},
                               {"max_position_error", e.max_position_error}});
    for (const auto& s : streams)
      j["streams"].push_back({{"encoding", s.encoding}, {"pace", s.pace}, {"clients", s.clients},
                              {"seconds", s.seconds}, {"steps_per_second", s.steps_per_second},
                              {"real_time_factor", s.real_time_factor},
                              {"delivered_fps_per_client", s.delivered_fps_per_client},
                              {"delivered_fraction", s.delivered_fraction},
                              {"megabytes_per_second", s.megabytes_per_second},
                              {"latency_median_ms", s.latency_median_ms},
                              {"latency_p99_ms", s.latency_p99_ms}, {"drops", s.drops}});
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("encoding, {} particles (median of 40 frames)\n", particles);
  fmt::print("{:<8} {:>12} {:>14} {:>16}\n", "encoding", "encode ms", "bytes/frame", "max pos error");
  for (const auto& e : encodes)
    fmt::print("{:<8} {:>12.3f} {:>14} {:>16.3g}\n", e.encoding, e.encode_ms_median, e.bytes_per_frame,
               e.max_position_error);
  fmt::print("\nstreaming, {} particles, {} frames/s target, {} s per row\n", particles, frame_rate, seconds);
  fmt::print("{:<5} {:<9} {:>7} {:>9} {:>6} {:>12} {:>9} {:>9} {:>10} {:>10} {:>7}\n", "enc", "pace",
             "clients", "steps/s", "rtf", "fps/client", "deliv %", "MB/s", "lat med ms", "lat p99 ms",
             "drops");
  for (const auto& s : streams)
    fmt::print("{:<5} {:<9} {:>7} {:>9.1f} {:>6.2f} {:>12.1f} {:>9.1f} {:>9.1f} {:>10.2f} {:>10.2f} {:>7}\n",
               s.encoding, s.pace, s.clients, s.steps_per_second, s.real_time_factor,
               s.delivered_fps_per_client, 100 * s.delivered_fraction, s.megabytes_per_second,
               s.latency_median_ms, s.latency_p99_ms, s.drops);
  return 0;
}
