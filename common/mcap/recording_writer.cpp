#include "mcap/recording_writer.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "mcap/mcap_error.hpp"
#include "mcap/recording_layout.hpp"

namespace fluidcast::embedded {
extern const unsigned char fluidcast_bfbs[];
extern const std::size_t fluidcast_bfbs_size;
}  // namespace fluidcast::embedded

namespace fluidcast::mcap {

namespace {

WriterOptions writer_options(const RecordingOptions& o) {
  WriterOptions w;
  w.profile = std::string(kRecordingProfile);
  w.library = "fluidcast-mcap 0.1";
  w.compression = o.compression;
  w.chunk_target_bytes = o.chunk_target_bytes;
  w.compression_level = o.compression_level;
  return w;
}

std::string to_text(float v) { return fmt::format("{}", v); }

Metadata scene_metadata(const SceneInfoData& s) {
  Metadata m;
  m.name = std::string(kSceneMetadataName);
  m.entries["scene_name"] = s.scene_name;
  m.entries["particle_count"] = std::to_string(s.particle_count);
  m.entries["particle_radius"] = to_text(s.particle_radius);
  m.entries["field_function"] = wire::EnumNameFieldFunction(s.field_function);
  m.entries["iso_level"] = to_text(s.iso_level);
  m.entries["frame_rate"] = to_text(s.frame_rate);
  m.entries["encoding"] = wire::EnumNameEncoding(s.encoding);
  m.entries["field_radius_scale"] = to_text(s.field_radius_scale);
  m.entries["domain_min"] = fmt::format("{} {} {}", s.domain.min.x, s.domain.min.y, s.domain.min.z);
  m.entries["domain_max"] = fmt::format("{} {} {}", s.domain.max.x, s.domain.max.y, s.domain.max.z);
  m.entries["source"] = wire::EnumNameSource(s.source);
  return m;
}

std::span<const std::uint8_t> strip_size_prefix(std::span<const std::uint8_t> bytes, std::string_view what) {
  if (bytes.size() < kSizePrefixBytes) throw McapError(fmt::format("{}: {} bytes is too short for a size prefix", what, bytes.size()));
  std::uint32_t size = 0;
  for (std::size_t i = 0; i < 4; ++i) size |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
  if (size != bytes.size() - kSizePrefixBytes)
    throw McapError(fmt::format("{}: size prefix says {} bytes but {} follow", what, size, bytes.size() - kSizePrefixBytes));
  return bytes.subspan(kSizePrefixBytes);
}

}  // namespace

RecordingWriter::RecordingWriter(const std::filesystem::path& path, const SceneInfoData& scene, RecordingOptions options)
    : writer_(path, writer_options(options)),
      scene_message_(encode_scene_info(scene)),
      chunk_seconds_(options.chunk_seconds) {
  if (!(chunk_seconds_ >= 0)) throw McapError(fmt::format("{}: chunk seconds must be >= 0", path.string()));
  const std::uint16_t schema = writer_.add_schema(
      std::string(kMessageSchemaName), std::string(kFlatbufferEncoding),
      std::span<const std::uint8_t>(embedded::fluidcast_bfbs, embedded::fluidcast_bfbs_size));
  scene_channel_ = writer_.add_channel(schema, std::string(kSceneTopic), std::string(kFlatbufferEncoding));
  frames_channel_ = writer_.add_channel(schema, std::string(kFramesTopic), std::string(kFlatbufferEncoding),
                                        {{"size_prefix", "none"}});
  writer_.add_metadata(scene_metadata(scene));
}

void RecordingWriter::write_scene(std::uint64_t log_time, std::int64_t wall_ns) {
  const auto data = strip_size_prefix(scene_message_->bytes(), "scene info");
  writer_.write_message(MessageHeader{scene_channel_, 0, log_time, static_cast<std::uint64_t>(std::max<std::int64_t>(wall_ns, 0))}, data);
  scene_written_ = true;
  // Its own chunk, on disk now: a file cut anywhere after this point still names its scene.
  writer_.flush();
  chunk_open_ = false;
}

void RecordingWriter::write_frame(std::span<const std::uint8_t> size_prefixed_frame, double sim_time, std::int64_t wall_ns) {
  const auto data = strip_size_prefix(size_prefixed_frame, fmt::format("frame {}", frames_));
  const std::uint64_t log_time = sim_time_to_ns(sim_time);
  if (!scene_written_) write_scene(log_time, wall_ns);
  // A chunk holds less than chunk_seconds of simulated time (a replay that seeks back starts a
  // new one as well): a crash loses at most that much.
  if (chunk_open_ && chunk_seconds_ > 0 && (sim_time - chunk_start_ >= chunk_seconds_ || sim_time < chunk_start_)) {
    writer_.flush();
    chunk_open_ = false;
  }
  if (!chunk_open_) {
    chunk_open_ = true;
    chunk_start_ = sim_time;
  }
  const std::uint64_t chunks_before = writer_.stats().chunks;
  writer_.write_message(MessageHeader{frames_channel_, static_cast<std::uint32_t>(frames_), log_time,
                                      static_cast<std::uint64_t>(std::max<std::int64_t>(wall_ns, 0))},
                        data);
  // The writer finished the chunk by size with this frame in it: the next frame opens a new one.
  if (writer_.stats().chunks != chunks_before) chunk_open_ = false;
  ++frames_;
}

void RecordingWriter::close() {
  if (!scene_written_) write_scene(0, wall_clock_ns());
  writer_.close();
}

}  // namespace fluidcast::mcap
