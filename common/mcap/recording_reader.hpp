#pragma once
/// Reads a fluidcast recording back: scene info, frame table (from the message indexes when the
/// file has a summary, else by loading each complete chunk), frames by index or nearest time,
/// each returned as the size-prefixed bytes that were recorded, ready to send unchanged.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mcap/mcap_reader.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::mcap {

/// One recorded frame.
struct RecordedFrame {
  /// Size-prefixed Message{Frame}, byte-identical to what was recorded; verified.
  SharedBuffer message;
  /// Simulated time (s) from the message log time.
  double sim_time = 0;
  /// Wall clock at recording (ns since the Unix epoch) from the publish time.
  std::int64_t wall_ns = 0;
  /// Position in the recording (0-based).
  std::size_t index = 0;
};

/// An open recording. Not thread-safe (it caches the last chunk it decompressed).
class RecordingReader {
 public:
  /// Opens and indexes `path`; throws McapError when it is not a readable fluidcast recording.
  explicit RecordingReader(const std::filesystem::path& path, ReaderLimits limits = {});

  [[nodiscard]] const SceneInfoData& scene_info() const { return scene_; }
  [[nodiscard]] std::size_t frame_count() const { return frames_.size(); }
  /// Simulated time of the first and last frame (s); 0 when there are none.
  [[nodiscard]] double start_time() const;
  [[nodiscard]] double end_time() const;
  /// Simulated time of frame `index` without reading it.
  [[nodiscard]] double frame_time(std::size_t index) const;
  /// The chunk that holds frame `index` (< frame_count()): frames of one chunk read back or fail
  /// together.
  [[nodiscard]] std::size_t chunk_of(std::size_t index) const { return frames_.at(index).chunk; }
  /// Reads and verifies frame `index` (< frame_count()). Throws McapError naming the chunk.
  [[nodiscard]] RecordedFrame read_frame(std::size_t index);
  /// Index of the frame whose time is nearest `sim_time` (earlier one on a tie); 0 if empty.
  [[nodiscard]] std::size_t seek(double sim_time) const;
  /// Warnings of the underlying reader plus chunks skipped as damaged.
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }
  [[nodiscard]] const McapReader& mcap() const { return reader_; }

 private:
  struct FrameEntry {
    std::uint64_t log_time = 0;
    std::size_t chunk = 0;
    std::uint64_t record_offset = 0;
  };
  const LoadedChunk& load_chunk(std::size_t chunk);
  void read_scene();

  McapReader reader_;
  SceneInfoData scene_;
  std::uint16_t frames_channel_ = 0;
  std::uint16_t scene_channel_ = 0;
  std::vector<FrameEntry> frames_;
  std::vector<std::string> warnings_;
  std::optional<std::size_t> cached_chunk_;
  LoadedChunk cache_;
};

/// Walks a recording in order for a replay: next frame, seek to a time, position.
class ReplayCursor {
 public:
  explicit ReplayCursor(RecordingReader& reader) : reader_(reader) {}
  /// The next frame, or nothing at the end.
  [[nodiscard]] std::optional<RecordedFrame> next();
  /// Positions on the frame nearest `sim_time`: next() returns it.
  void seek(double sim_time) { position_ = reader_.seek(sim_time); }
  /// Back to the first frame (looping replays).
  void rewind() { position_ = 0; }
  [[nodiscard]] std::size_t position() const { return position_; }
  [[nodiscard]] bool at_end() const { return position_ >= reader_.frame_count(); }

 private:
  RecordingReader& reader_;
  std::size_t position_ = 0;
};

}  // namespace fluidcast::mcap
