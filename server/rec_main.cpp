// fluidcast-rec: inspects and repairs fluidcast recordings (MCAP files).
//   info FILE           summary: frames, duration, particles, scene, chunks, compression
//   verify FILE         reads everything, checks every CRC, index and frame; exit 1 on damage
//   recover IN OUT      rewrites a damaged or unfinished recording with a full index
//   cut IN OUT --start T0 --end T1   copies the frames with T0 <= time <= T1 into a new file
#include <cstdio>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/logging.hpp"
#include "mcap/mcap_error.hpp"
#include "mcap/mcap_verifier.hpp"
#include "mcap/recording_reader.hpp"
#include "mcap/recording_writer.hpp"

namespace {

using fluidcast::mcap::McapError;

int info(const std::string& path) {
  fluidcast::mcap::RecordingReader reader(path);
  const auto& m = reader.mcap();
  const auto& scene = reader.scene_info();
  std::map<std::string, int> compressions;
  std::uint64_t compressed = 0, uncompressed = 0;
  for (const auto& c : m.chunk_indexes()) {
    ++compressions[c.compression.empty() ? "none" : c.compression];
    compressed += c.compressed_size;
    uncompressed += c.uncompressed_size;
  }
  std::string compression_list;
  for (const auto& [name, count] : compressions) compression_list += fmt::format("{}{} ({} chunks)", compression_list.empty() ? "" : ", ", name, count);
  fmt::print("file:        {} ({} bytes)\n", path, m.file_size());
  fmt::print("state:       {}\n", m.has_summary() ? "closed, indexed" : "NOT closed (no summary): indexed by scanning; run `fluidcast-rec recover`");
  fmt::print("writer:      profile '{}', library '{}'\n", m.header().profile, m.header().library);
  fmt::print("scene:       '{}', {} particles of radius {} m, domain [{} {} {}]..[{} {} {}], {} fps\n", scene.scene_name,
             scene.particle_count, scene.particle_radius, scene.domain.min.x, scene.domain.min.y, scene.domain.min.z,
             scene.domain.max.x, scene.domain.max.y, scene.domain.max.z, scene.frame_rate);
  fmt::print("frames:      {}\n", reader.frame_count());
  fmt::print("time:        {:.6f} s .. {:.6f} s (duration {:.6f} s)\n", reader.start_time(), reader.end_time(),
             reader.end_time() - reader.start_time());
  fmt::print("messages:    {}\n", m.statistics().message_count);
  fmt::print("chunks:      {}\n", m.chunk_indexes().size());
  fmt::print("compression: {}; {} -> {} bytes (ratio {:.2f})\n", compression_list.empty() ? "-" : compression_list, uncompressed,
             compressed, compressed > 0 ? static_cast<double>(uncompressed) / static_cast<double>(compressed) : 0.0);
  for (const auto& w : reader.warnings()) fmt::print("warning:     {}\n", w);
  return 0;
}

int verify(const std::string& path) {
  const auto report = fluidcast::mcap::verify_mcap(path);
  std::size_t bad_frames = 0, frames = 0;
  std::vector<std::string> frame_errors;
  if (report.problems.empty()) {
    try {
      fluidcast::mcap::RecordingReader reader(path);
      frames = reader.frame_count();
      for (std::size_t i = 0; i < reader.frame_count(); ++i) {
        try {
          (void)reader.read_frame(i);
        } catch (const McapError& e) {
          ++bad_frames;
          if (frame_errors.size() < 10) frame_errors.push_back(e.what());
        }
      }
    } catch (const McapError& e) {
      frame_errors.push_back(e.what());
      ++bad_frames;
    }
  }
  for (const auto& p : report.problems) fmt::print(stderr, "{}: {}\n", path, p.message);
  for (const auto& e : frame_errors) fmt::print(stderr, "{}\n", e);
  if (report.ok() && bad_frames == 0) {
    fmt::print("{}: OK: {} chunks, {} messages, {} frames verified\n", path, report.chunks, report.messages, frames);
    return 0;
  }
  fmt::print("{}: DAMAGED: {} problem(s)\n", path, report.problems.size() + bad_frames);
  return 1;
}

/// Copies the readable frames with start <= time <= end into a new, fully indexed recording.
int copy(const std::string& in, const std::string& out, double start, double end, const std::string& compression_text,
         std::uint64_t chunk_bytes, const char* verb) {
  fluidcast::mcap::RecordingOptions options;
  if (!fluidcast::mcap::parse_compression(compression_text, options.compression)) {
    spdlog::error("--compression: '{}' is not one of none, lz4, zstd", compression_text);
    return 2;
  }
  options.chunk_target_bytes = chunk_bytes;
  fluidcast::mcap::RecordingReader reader(in);
  for (const auto& w : reader.warnings()) spdlog::warn("{}: {}", in, w);
  auto scene = reader.scene_info();
  fluidcast::mcap::RecordingWriter writer(out, scene, options);
  std::size_t copied = 0, lost = 0;
  // A damaged chunk fails every frame in it the same way: one warning per run of frames that
  // fail alike, with their range, not one per frame.
  std::string damage;
  std::size_t damage_first = 0, damage_last = 0;
  const auto say_damage = [&] {
    if (damage.empty()) return;
    spdlog::warn("{} (frames {}..{}, {} skipped)", damage, damage_first, damage_last, damage_last - damage_first + 1);
    damage.clear();
  };
  const std::size_t first = reader.seek(start);
  for (std::size_t i = first; i < reader.frame_count(); ++i) {
    const double t = reader.frame_time(i);
    if (t < start) continue;
    if (t > end) break;
    try {
      const auto frame = reader.read_frame(i);
      say_damage();
      writer.write_frame(frame.message->bytes(), frame.sim_time, frame.wall_ns);
      ++copied;
    } catch (const McapError& e) {
      ++lost;
      if (damage != e.what() || damage_last + 1 != i) {
        say_damage();
        damage = e.what();
        damage_first = i;
      }
      damage_last = i;
    }
  }
  say_damage();
  writer.close();
  fmt::print("{}: {} {} frames into {} ({} unreadable)\n", in, verb, copied, out, lost);
  if (copied == 0 && lost == 0 && reader.frame_count() > 0) {
    spdlog::error("{}: no frame between {} s and {} s: the recording holds {} .. {} s", in, start, end,
                  reader.start_time(), reader.end_time());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-rec: inspects, verifies, recovers and cuts fluidcast recordings (MCAP files)."};
  app.require_subcommand(1);
  std::string log_level = "info";
  fluidcast::app::add_log_level_option(app, log_level);
  std::string file, out, compression = "zstd";
  double start = 0, end = 1e300;
  std::uint64_t chunk_bytes = 4u << 20;

  auto* info_cmd = app.add_subcommand("info", "Summary: frames, duration, particles, scene, chunks, compression");
  info_cmd->add_option("FILE", file, "Recording")->required();
  auto* verify_cmd = app.add_subcommand("verify", "Full verification; exit status 1 when anything is damaged");
  verify_cmd->add_option("FILE", file, "Recording")->required();
  auto* recover_cmd = app.add_subcommand("recover", "Rewrite an unfinished or damaged recording with a full index");
  recover_cmd->add_option("IN", file, "Damaged or unfinished recording")->required();
  recover_cmd->add_option("OUT", out, "New recording")->required();
  auto* cut_cmd = app.add_subcommand("cut", "Copy a time range into a new recording");
  cut_cmd->add_option("IN", file, "Recording")->required();
  cut_cmd->add_option("OUT", out, "New recording")->required();
  cut_cmd->add_option("--start", start, "First simulated time to keep (s)");
  cut_cmd->add_option("--end", end, "Last simulated time to keep (s)");
  for (auto* cmd : {recover_cmd, cut_cmd}) {
    cmd->add_option("--compression", compression, "none, lz4 or zstd")->capture_default_str();
    cmd->add_option("--chunk-bytes", chunk_bytes, "Target uncompressed chunk size")->capture_default_str();
  }
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);

  try {
    if (*info_cmd) return info(file);
    if (*verify_cmd) return verify(file);
    if (*recover_cmd) return copy(file, out, 0, 1e300, compression, chunk_bytes, "recovered");
    if (*cut_cmd) {
      if (end < start) {
        spdlog::error("--end {} is before --start {}", end, start);
        return 2;
      }
      return copy(file, out, start, end, compression, chunk_bytes, "cut");
    }
  } catch (const McapError& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 2;
}
