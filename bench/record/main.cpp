// fluidcast-bench-record: recording and replay figures for 100k-particle frames.
//   write:   RecordingWriter throughput (MB/s of frame bytes, frames/s) and compression ratio
//   read:    RecordingReader throughput (open + read and verify every frame)
//   60 fps:  a producer pushing a frame every 1/60 s into FrameRecorder; the share of its time
//            spent blocked by back-pressure is the slowdown recording causes a live run
//   pacing:  a replay loop sending each frame at its recorded time: median and p99 of
//            (actual - intended) send time
// Prints a table; --json prints the figures as JSON. Medians over --repeat runs.
// With --scene: the real solver on that scene, unpaced, without recording and recording every
// frame (none, lz4, zstd): frames/s and the slowdown recording causes (what a user sees).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "mcap/recording_reader.hpp"
#include "mcap/recording_writer.hpp"
#include "net/broadcaster.hpp"
#include "net/frame_loop.hpp"
#include "recording/frame_recorder.hpp"
#include "scene/scene.hpp"
#include "sources/live_source.hpp"
#include "sources/recorder_sink.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using fluidcast::mcap::Compression;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

/// Frames that look like a settling fluid: particles on a jittered lattice drifting smoothly,
/// so their floats have the structure (not the randomness) of simulation output.
std::vector<fluidcast::SharedBuffer> make_frames(std::size_t particles, std::size_t frames) {
  std::vector<fluidcast::SharedBuffer> out;
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(particles))));
  std::vector<fluidcast::wire::Particle> p(particles);
  std::uint32_t seed = 12345;
  std::vector<float> jitter(particles * 3);
  for (auto& j : jitter) {
    seed = seed * 1664525u + 1013904223u;
    j = (static_cast<float>(seed >> 8) / 16777216.0f - 0.5f) * 0.002f;
  }
  for (std::size_t f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f) / 60.0f;
    for (std::size_t i = 0; i < particles; ++i) {
      const float x = static_cast<float>(i % side) / static_cast<float>(side);
      const float y = static_cast<float>((i / side) % side) / static_cast<float>(side);
      const float z = static_cast<float>(i / (side * side)) / static_cast<float>(side);
      p[i] = fluidcast::wire::Particle(x + 0.02f * std::sin(6.0f * y + t) + jitter[3 * i], y * (1.0f - 0.1f * t) + jitter[3 * i + 1],
                                       z + 0.02f * std::cos(6.0f * x + t) + jitter[3 * i + 2], 0.01f);
    }
    out.push_back(fluidcast::encode_frame(fluidcast::FrameHeader{f, t, 0}, p));
  }
  return out;
}

struct Figures {
  std::string compression;
  double write_mb_s = 0, write_fps = 0, ratio = 0;
  double read_mb_s = 0, read_fps = 0;
  double slowdown_percent = 0, max_wait_ms = 0;
  double pacing_median_us = 0, pacing_p99_us = 0;
};

/// The solver on `scene` unpaced, recording every frame to `path` with `compression` when
/// `record`: frames per second over frames warmup+1 .. warmup+measured, the same simulated work
/// in every run (a CFL step makes the cost of a frame depend on where the flow is).
double solver_frames_per_second(const std::string& scene_name, int threads, bool record, Compression compression,
                                const std::filesystem::path& path, std::uint64_t warmup, std::uint64_t measured,
                                std::uint64_t chunk_bytes) {
  const auto scene = fluidcast::scene::load_scene(scene_name);
  fluidcast::sources::LiveSource source(scene, {fluidcast::wire::Encoding::Q16, threads});
  fluidcast::net::Broadcaster broadcaster(source.scene_info());
  std::shared_ptr<fluidcast::sources::RecorderSink> sink;
  if (record) {
    fluidcast::RecorderOptions options;
    options.compression = compression;
    options.chunk_target_bytes = chunk_bytes;
    sink = std::make_shared<fluidcast::sources::RecorderSink>(path, broadcaster.scene_info(), options);
    broadcaster.add_lossless(sink);
  }
  const double duration = static_cast<double>(warmup + measured) / scene.frame_rate;
  fluidcast::net::FrameLoop loop(source, broadcaster, {fluidcast::net::Pacing::max, duration, false, false});
  loop.start();
  while (loop.counters().frames < warmup) std::this_thread::sleep_for(std::chrono::microseconds(200));
  const auto start = Clock::now();
  const auto first = loop.counters().frames;
  while (!loop.counters().finished) std::this_thread::sleep_for(std::chrono::microseconds(200));
  const double wall = seconds_since(start);
  const auto done = loop.counters().frames;
  loop.stop();
  if (sink) sink->close();  // after the clock: closing writes the queue's rest and the summary
  std::filesystem::remove(path);
  return static_cast<double>(done - first) / wall;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-bench-record: MCAP recording write/read throughput, 60 fps back-pressure, replay pacing"};
  std::size_t particles = 100000, frames = 60;
  int repeat = 3;
  std::uint64_t chunk_bytes = 4u << 20;
  std::string dir = std::filesystem::temp_directory_path().string();
  bool json = false;
  app.add_option("--particles", particles, "Particles per frame")->capture_default_str();
  app.add_option("--frames", frames, "Frames per run (the 60 fps and pacing runs last frames/60 s)")->capture_default_str();
  app.add_option("--repeat", repeat, "Runs per figure (median reported)")->capture_default_str();
  app.add_option("--chunk-bytes", chunk_bytes, "Chunk target size")->capture_default_str();
  app.add_option("--dir", dir, "Where the scratch recording goes")->capture_default_str();
  app.add_flag("--json", json, "Machine-readable output");
  std::string scene_name;
  int threads = 0;
  std::uint64_t warmup_frames = 30, measured_frames = 120;
  app.add_option("--scene", scene_name,
                 "Measure the real solver on this scene unpaced, without and with recording (none, lz4, zstd), "
                 "instead of the synthetic frames");
  app.add_option("--threads", threads, "Solver threads with --scene (0 = all cores)")->capture_default_str();
  app.add_option("--warmup-frames", warmup_frames, "Frames run before the clock starts (--scene)")->capture_default_str();
  app.add_option("--measured-frames", measured_frames, "Frames timed per --scene run")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (!scene_name.empty()) {
    const std::string& scene = scene_name;
    const auto path = std::filesystem::path(dir) / fmt::format("fluidcast-bench-record-{}.mcap", ::getpid());
    struct Row {
      std::string recording;
      std::vector<double> fps;
    };
    std::vector<Row> rows{{"off", {}}, {"none", {}}, {"lz4", {}}, {"zstd", {}}};
    try {
      // Alternating rounds, so that the machine's drift falls on every row alike.
      for (int r = 0; r < repeat; ++r)
        for (auto& row : rows) {
          const Compression c = row.recording == "zstd" ? Compression::zstd
                                : row.recording == "lz4" ? Compression::lz4
                                                         : Compression::none;
          row.fps.push_back(solver_frames_per_second(scene, threads, row.recording != "off", c, path, warmup_frames,
                                                     measured_frames, chunk_bytes));
        }
    } catch (const std::exception& e) {
      fmt::print(stderr, "--scene {}: {}\n", scene, e.what());
      return 2;
    }
    const double base = median(rows.front().fps);
    if (json) {
      nlohmann::json j;
      j["scene"] = scene;
      j["threads"] = threads;
      j["repeat"] = repeat;
      for (const auto& row : rows)
        j["runs"].push_back({{"recording", row.recording}, {"frames_per_second_median", median(row.fps)},
                             {"frames_per_second", row.fps},
                             {"slowdown", base > 0 ? 1.0 - median(row.fps) / base : 0.0}});
      fmt::print("{}\n", j.dump(2));
      return 0;
    }
    fmt::print("the solver on scene {} unpaced, {} solver threads, frames {}..{} timed, median of {} alternating "
               "rounds\n",
               scene, threads, warmup_frames + 1, warmup_frames + measured_frames, repeat);
    fmt::print("{:<10} {:>12} {:>10}   {}\n", "recording", "frames/s", "slowdown", "runs");
    for (const auto& row : rows) {
      std::string runs;
      for (const double v : row.fps) runs += fmt::format("{:.2f} ", v);
      fmt::print("{:<10} {:>12.2f} {:>9.1f}%   {}\n", row.recording, median(row.fps),
                 base > 0 ? 100 * (1.0 - median(row.fps) / base) : 0.0, runs);
    }
    return 0;
  }

  const auto data = make_frames(particles, frames);
  double frame_bytes = 0;
  for (const auto& f : data) frame_bytes += static_cast<double>(f->size());
  fluidcast::SceneInfoData scene;
  scene.particle_count = static_cast<std::uint32_t>(particles);
  scene.scene_name = "bench_record";
  const auto path = std::filesystem::path(dir) / fmt::format("fluidcast-bench-record-{}.mcap", ::getpid());

  std::vector<Figures> results;
  for (const Compression c : {Compression::none, Compression::lz4, Compression::zstd}) {
    Figures fig;
    fig.compression = c == Compression::none ? "none" : std::string(fluidcast::mcap::compression_name(c));
    std::vector<double> write_s, read_s, slowdown, max_wait, pacing_median, pacing_p99;
    for (int r = 0; r < repeat; ++r) {
      {  // write throughput
        fluidcast::mcap::RecordingOptions options{c, chunk_bytes, 1};
        const auto start = Clock::now();
        fluidcast::mcap::RecordingWriter writer(path, scene, options);
        for (std::size_t i = 0; i < data.size(); ++i) writer.write_frame(data[i]->bytes(), static_cast<double>(i) / 60.0, 0);
        writer.close();
        write_s.push_back(seconds_since(start));
        fig.ratio = frame_bytes / static_cast<double>(std::filesystem::file_size(path));
      }
      {  // read throughput
        const auto start = Clock::now();
        fluidcast::mcap::RecordingReader reader(path);
        for (std::size_t i = 0; i < reader.frame_count(); ++i) (void)reader.read_frame(i);
        read_s.push_back(seconds_since(start));
      }
      {  // replay pacing: read ahead, sleep until due, "send"
        fluidcast::mcap::RecordingReader reader(path);
        std::vector<double> errors;
        const auto start = Clock::now() + std::chrono::milliseconds(20);
        for (std::size_t i = 0; i < reader.frame_count(); ++i) {
          const auto frame = reader.read_frame(i);
          const auto due = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(frame.sim_time - reader.start_time()));
          std::this_thread::sleep_until(due);
          errors.push_back(std::chrono::duration<double, std::micro>(Clock::now() - due).count());
        }
        pacing_median.push_back(median(errors));
        pacing_p99.push_back(percentile(errors, 0.99));
      }
      {  // a 60 fps producer and the recorder's back-pressure
        fluidcast::RecorderOptions options;
        options.compression = c;
        options.chunk_target_bytes = chunk_bytes;
        fluidcast::FrameRecorder recorder(path, scene, options);
        const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / 60.0));
        const auto start = Clock::now();
        for (std::size_t i = 0; i < data.size(); ++i) {
          std::this_thread::sleep_until(start + period * static_cast<long>(i));
          (void)recorder.push(data[i], static_cast<double>(i) / 60.0, 0);
        }
        const double run = seconds_since(start);
        recorder.close();
        const auto s = recorder.stats();
        slowdown.push_back(100.0 * std::chrono::duration<double>(s.total_wait).count() / run);
        max_wait.push_back(std::chrono::duration<double, std::milli>(s.max_wait).count());
      }
    }
    const double n = static_cast<double>(data.size());
    fig.write_mb_s = frame_bytes / 1e6 / median(write_s);
    fig.write_fps = n / median(write_s);
    fig.read_mb_s = frame_bytes / 1e6 / median(read_s);
    fig.read_fps = n / median(read_s);
    fig.slowdown_percent = median(slowdown);
    fig.max_wait_ms = median(max_wait);
    fig.pacing_median_us = median(pacing_median);
    fig.pacing_p99_us = median(pacing_p99);
    results.push_back(fig);
  }
  std::filesystem::remove(path);

  if (json) {
    std::string out = fmt::format("{{\"particles\": {}, \"frames\": {}, \"frame_bytes\": {}, \"repeat\": {}, \"results\": [", particles,
                                  frames, static_cast<std::uint64_t>(frame_bytes / static_cast<double>(frames)), repeat);
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& f = results[i];
      out += fmt::format("{}{{\"compression\": \"{}\", \"write_mb_s\": {:.1f}, \"write_frames_s\": {:.1f}, \"ratio\": {:.3f}, "
                         "\"read_mb_s\": {:.1f}, \"read_frames_s\": {:.1f}, \"slowdown_60fps_percent\": {:.3f}, \"max_wait_ms\": {:.3f}, "
                         "\"pacing_median_us\": {:.1f}, \"pacing_p99_us\": {:.1f}}}",
                         i ? ", " : "", f.compression, f.write_mb_s, f.write_fps, f.ratio, f.read_mb_s, f.read_fps, f.slowdown_percent,
                         f.max_wait_ms, f.pacing_median_us, f.pacing_p99_us);
    }
    fmt::print("{}]}}\n", out);
    return 0;
  }
  fmt::print("{} particles/frame, {:.2f} MB/frame, {} frames, median of {} runs\n\n", particles, frame_bytes / 1e6 / static_cast<double>(frames),
             frames, repeat);
  fmt::print("{:<6} {:>10} {:>10} {:>7} {:>10} {:>10} {:>14} {:>12} {:>12} {:>10}\n", "codec", "write MB/s", "write f/s", "ratio",
             "read MB/s", "read f/s", "60fps slowdown", "max wait ms", "pacing med", "pacing p99");
  for (const auto& f : results)
    fmt::print("{:<6} {:>10.1f} {:>10.1f} {:>7.2f} {:>10.1f} {:>10.1f} {:>13.2f}% {:>12.2f} {:>10.0f}us {:>8.0f}us\n", f.compression,
               f.write_mb_s, f.write_fps, f.ratio, f.read_mb_s, f.read_fps, f.slowdown_percent, f.max_wait_ms, f.pacing_median_us,
               f.pacing_p99_us);
  return 0;
}
