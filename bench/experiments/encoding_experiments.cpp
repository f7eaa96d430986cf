#include "encoding_experiments.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <unistd.h>
#include <vector>

#include "mcap/recording_reader.hpp"
#include "mcap/recording_writer.hpp"
#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"
#include "protocol/protocol.hpp"
#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// One solver frame as the live source would send it, plus the exact positions.
struct SourceFrame {
  std::vector<float> x, y, z;
  double sim_time = 0;
};

const wire::Frame& frame_of(const SharedBuffer& message) {
  ParserLimits limits;
  limits.max_message_bytes = kMaxServerMessageBytes;
  const auto verified = verify_message(message->bytes(), limits);
  if (verified.status != ParseStatus::good) throw std::runtime_error("encoded frame does not verify: " + verified.error);
  return *message_root(message->bytes())->payload_as_Frame();
}

}  // namespace

ResultTable run_encoding(const ExperimentOptions& options) {
  ResultTable table("encoding", {"encoding", "compression", "bytes_per_frame", "bytes_per_particle",
                                 "max_position_error_m", "max_error_spacings", "encode_ms", "lossless"});
  scene::Scene s = scene::load_scene("dam_break");
  s.particle_spacing = options.quick ? 0.04f : 0.02f;
  const int frame_count = options.quick ? 6 : 20;
  sph::Solver solver(s, options.threads);
  std::vector<SourceFrame> frames;
  for (int f = 0; f < frame_count; ++f) {
    // Every third output frame (20 Hz) so the frames differ as a recording's would.
    for (int k = 0; k < 3; ++k) solver.advance_frame();
    frames.push_back({{solver.x().begin(), solver.x().end()}, {solver.y().begin(), solver.y().end()},
                      {solver.z().begin(), solver.z().end()}, solver.time()});
  }
  const std::size_t particles = solver.size();
  const float radius = s.particle_spacing;
  const auto temp = std::filesystem::temp_directory_path() / fmt::format("fluidcast-experiments-{}", getpid());
  std::filesystem::create_directories(temp);

  for (const auto encoding : {wire::Encoding::F32, wire::Encoding::Q16}) {
    const bool q16 = encoding == wire::Encoding::Q16;
    FrameEncoding how;
    how.encoding = encoding;
    how.q16_box = s.domain;
    std::vector<SharedBuffer> messages;
    double bytes = 0, max_error = 0, encode_ms = 0;
    std::vector<wire::Particle> decoded;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      ParticleView view;
      view.x = frames[f].x, view.y = frames[f].y, view.z = frames[f].z;
      view.radius = radius;
      const auto start = Clock::now();
      SharedBuffer m = encode_frame({f, frames[f].sim_time, 0}, view, how);
      encode_ms += ms_since(start);
      bytes += static_cast<double>(m->size());
      decode_particles(frame_of(m), decoded);
      if (decoded.size() != particles) throw std::runtime_error("decoded particle count differs");
      for (std::size_t i = 0; i < particles; ++i)
        max_error = std::max({max_error, std::abs(double(decoded[i].x()) - frames[f].x[i]),
                              std::abs(double(decoded[i].y()) - frames[f].y[i]),
                              std::abs(double(decoded[i].z()) - frames[f].z[i])});
      messages.push_back(std::move(m));
    }
    const double n = static_cast<double>(frames.size());
    const char* name = q16 ? "q16" : "f32";
    table.add_row(fmt::format("wire {}", name),
                  {q16 ? 1.0 : 0.0, kNaN, bytes / n, bytes / n / static_cast<double>(particles), max_error,
                   max_error / s.particle_spacing, encode_ms / n, kNaN});  // lossless: recordings only

    for (const auto compression : {mcap::Compression::none, mcap::Compression::lz4, mcap::Compression::zstd}) {
      const auto path = temp / fmt::format("{}_{}.mcap", name, static_cast<int>(compression));
      SceneInfoData info = scene::scene_info(s, particles);
      info.encoding = encoding;
      mcap::RecordingOptions ro;
      ro.compression = compression;
      const auto start = Clock::now();
      {
        mcap::RecordingWriter writer(path, info, ro);
        for (std::size_t f = 0; f < messages.size(); ++f)
          writer.write_frame(messages[f]->bytes(), frames[f].sim_time, 0);
        writer.close();
      }
      const double write_ms = ms_since(start) / n;
      mcap::RecordingReader reader(path);
      bool lossless = reader.frame_count() == messages.size();
      for (std::size_t f = 0; lossless && f < messages.size(); ++f) {
        const mcap::RecordedFrame recorded = reader.read_frame(f);  // owns the bytes `back` views
        const auto back = recorded.message->bytes();
        const auto sent = messages[f]->bytes();
        lossless = std::equal(back.begin(), back.end(), sent.begin(), sent.end());
      }
      const double file_bytes = static_cast<double>(std::filesystem::file_size(path));
      const std::string cname = compression == mcap::Compression::none ? "none" : std::string(mcap::compression_name(compression));
      table.add_row(fmt::format("recording {} {}", name, cname),
                    {q16 ? 1.0 : 0.0, static_cast<double>(static_cast<int>(compression)), file_bytes / n,
                     file_bytes / n / static_cast<double>(particles), max_error, max_error / s.particle_spacing,
                     write_ms, lossless ? 1.0 : 0.0},
                    lossless);
    }
  }
  std::filesystem::remove_all(temp);
  table.add_note(fmt::format("built-in dam break, dx = {} m, {} particles, {} frames 1/20 s apart; q16 box = the "
                             "domain; recordings: default chunks (4 MiB), level 1; encode_ms = encode (wire) or "
                             "write+close (recording) per frame; bytes include the MCAP header, schema and summary",
                             s.particle_spacing, particles, frames.size()));
  return table;
}

}  // namespace fluidcast::bench
