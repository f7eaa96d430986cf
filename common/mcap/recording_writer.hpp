#pragma once
/// Writes a fluidcast recording: the fluidcast.wire.Message binary schema, the /scene and
/// /frames channels, the scene as metadata, then every frame. Synchronous; the server's
/// FrameRecorder runs one on its own thread, the headless client may call it directly.

#include <cstdint>
#include <filesystem>
#include <span>

#include "mcap/mcap_writer.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::mcap {

/// Chunking and compression of a recording.
struct RecordingOptions {
  Compression compression = Compression::lz4;
  std::uint64_t chunk_target_bytes = 4u << 20;
  int compression_level = 1;
  /// A chunk is also finished (and handed to the OS) once it holds this much simulated time, so
  /// that a crash loses at most this much of the run; 0: by size only.
  double chunk_seconds = 1.0;
};

/// One recording file being written.
class RecordingWriter {
 public:
  /// Creates `path` and writes header, schema, channels and the scene metadata. The /scene
  /// message goes out in a chunk of its own, on disk before the first frame's chunk, so that any
  /// recovered file has it.
  RecordingWriter(const std::filesystem::path& path, const SceneInfoData& scene, RecordingOptions options = {});

  /// Records one size-prefixed Message{Frame} (as sent on the wire) at simulated time
  /// `sim_time` (s) and wall time `wall_ns`. Throws McapError if the bytes are not size-prefixed.
  void write_frame(std::span<const std::uint8_t> size_prefixed_frame, double sim_time, std::int64_t wall_ns);
  /// Hands the open chunk to the OS now.
  void flush() { writer_.flush(); }
  /// Writes the summary and footer.
  void close();

  [[nodiscard]] const WriterStats& stats() const { return writer_.stats(); }
  [[nodiscard]] std::uint64_t frames() const { return frames_; }

 private:
  void write_scene(std::uint64_t log_time, std::int64_t wall_ns);

  McapWriter writer_;
  SharedBuffer scene_message_;
  std::uint16_t frames_channel_ = 0;
  std::uint16_t scene_channel_ = 0;
  bool scene_written_ = false;
  std::uint64_t frames_ = 0;
  double chunk_seconds_ = 1.0;
  /// Simulated time of the open chunk's first frame, while a chunk is open.
  bool chunk_open_ = false;
  double chunk_start_ = 0;
};

}  // namespace fluidcast::mcap
