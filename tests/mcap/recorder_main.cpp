// fluidcast-test-recorder: writes a recording of synthetic frames through FrameRecorder, as the
// server does, for the tests that need a real writer process (SIGKILL mid-run, the independent
// npm reader). With --keep-going it records forever (one frame per 5 ms) until it is killed.
// With --expected FILE it writes what a reader must find (count, times, first frame) as JSON.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "mcap/mcap_error.hpp"
#include "mcap/recording_layout.hpp"
#include "recording/frame_recorder.hpp"

namespace {

fluidcast::SharedBuffer frame(std::uint64_t sequence, double sim_time, std::size_t n) {
  std::vector<fluidcast::wire::Particle> particles;
  particles.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float a = static_cast<float>(i) * 0.37f + static_cast<float>(sequence) * 0.05f;
    particles.emplace_back(0.5f + 0.3f * std::cos(a), std::fmod(static_cast<float>(i) * 0.001f, 1.0f), 0.5f + 0.3f * std::sin(a), 0.01f);
  }
  return fluidcast::encode_frame(fluidcast::FrameHeader{sequence, sim_time, 0}, particles);
}

std::string hex(std::span<const std::uint8_t> bytes) {
  std::string out;
  out.reserve(bytes.size() * 2);
  for (const auto b : bytes) out += fmt::format("{:02x}", b);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-test-recorder: writes a synthetic recording through FrameRecorder"};
  std::string path, expected, compression = "zstd";
  std::size_t frames = 30, particles = 1000;
  std::uint64_t chunk_bytes = 64 * 1024;
  bool keep_going = false;
  app.add_option("OUT", path, "Recording to write")->required();
  app.add_option("--frames", frames, "Frames to write");
  app.add_option("--particles", particles, "Particles per frame");
  app.add_option("--compression", compression, "none, lz4, zstd");
  app.add_option("--chunk-bytes", chunk_bytes, "Target chunk size");
  app.add_option("--expected", expected, "Write the expected content as JSON here");
  app.add_flag("--keep-going", keep_going, "After --frames, keep recording until killed");
  CLI11_PARSE(app, argc, argv);

  fluidcast::RecorderOptions options;
  if (!fluidcast::mcap::parse_compression(compression, options.compression)) {
    std::fprintf(stderr, "unknown compression %s\n", compression.c_str());
    return 2;
  }
  options.chunk_target_bytes = chunk_bytes;
  fluidcast::SceneInfoData scene;
  scene.scene_name = "test_recorder";
  scene.particle_count = static_cast<std::uint32_t>(particles);
  try {
    fluidcast::FrameRecorder recorder(path, scene, options);
    std::vector<std::string> log_times, publish_times;
    std::string first;
    for (std::size_t i = 0; i < frames || keep_going; ++i) {
      const double t = static_cast<double>(i) / 60.0;
      const std::int64_t wall = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 16'666'667;
      auto f = frame(i, t, particles);
      if (i == 0) first = hex(f->bytes().subspan(fluidcast::kSizePrefixBytes));
      if (i < frames) {
        log_times.push_back(std::to_string(fluidcast::mcap::sim_time_to_ns(t)));
        publish_times.push_back(std::to_string(wall));
      }
      (void)recorder.push(std::move(f), t, wall);
      if (i >= frames) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    recorder.close();
    if (!expected.empty()) {
      std::FILE* out = std::fopen(expected.c_str(), "w");
      if (out == nullptr) return 1;
      std::string json = fmt::format("{{\"frames\": {}, \"log_times\": [\"{}\"], \"publish_times\": [\"{}\"], \"first_frame_hex\": \"{}\"}}\n",
                                     frames, fmt::join(log_times, "\", \""), fmt::join(publish_times, "\", \""), first);
      std::fputs(json.c_str(), out);
      std::fclose(out);
    }
    const auto s = recorder.stats();
    std::printf("wrote %llu frames, %llu chunks, %llu bytes\n", static_cast<unsigned long long>(s.frames_written),
                static_cast<unsigned long long>(s.chunks), static_cast<unsigned long long>(s.file_bytes));
  } catch (const fluidcast::mcap::McapError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
