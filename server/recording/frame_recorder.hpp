#pragma once
/// Records encoded frames to an MCAP file on a thread of its own. Lossless: its queue is
/// bounded, and when the disk falls behind push() blocks the caller (the simulation) instead of
/// dropping frames, and reports how long it waited, so the stats say how much recording slowed
/// the run. See docs/recording-format.md.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>

#include "mcap/recording_writer.hpp"
#include "protocol/messages.hpp"

namespace fluidcast {

/// Settings of a FrameRecorder.
struct RecorderOptions {
  /// lz4 by default: it keeps up with 100k particles at 60 fps on 2 busy cores, zstd level 1 does
  /// not always (docs/performance/record.md); recompress offline with `fluidcast-rec cut --compression zstd`.
  mcap::Compression compression = mcap::Compression::lz4;
  std::uint64_t chunk_target_bytes = 4u << 20;
  int compression_level = 1;
  /// Simulated seconds after which a chunk is finished whatever its size (a crash loses at most
  /// this much); 0: by size only.
  double chunk_seconds = 1.0;
  /// Frames that may wait for the writer thread before push() blocks.
  std::size_t queue_frames = 16;
};

/// What a recorder has done so far.
struct RecorderStats {
  std::uint64_t frames_pushed = 0;
  std::uint64_t frames_written = 0;
  std::uint64_t chunks = 0;
  std::uint64_t file_bytes = 0;
  std::uint64_t uncompressed_bytes = 0;
  /// Pushes that had to wait for queue space, and the time they waited (back-pressure).
  std::uint64_t pushes_waited = 0;
  std::chrono::nanoseconds total_wait{0};
  std::chrono::nanoseconds max_wait{0};
  std::size_t queue_high_water = 0;
  /// Set when the writer thread failed (disk full, ...); push() and close() then throw.
  std::string error;
};

/// A broadcaster subscriber that writes every frame it is given to one recording file.
class FrameRecorder {
 public:
  /// Creates the file and starts the writer thread. Throws mcap::McapError naming the path.
  FrameRecorder(const std::filesystem::path& path, const SceneInfoData& scene, RecorderOptions options = {});
  /// Closes (summary + footer) if close() was not called; errors are only logged in stats.
  ~FrameRecorder();
  FrameRecorder(const FrameRecorder&) = delete;
  FrameRecorder& operator=(const FrameRecorder&) = delete;

  /// Queues a size-prefixed Message{Frame} recorded at simulated time `sim_time` (s) and wall
  /// time `wall_ns`. Blocks while the queue is full and returns how long it blocked. Throws
  /// mcap::McapError if the writer failed or the recorder is closed.
  std::chrono::nanoseconds push(SharedBuffer frame, double sim_time, std::int64_t wall_ns);
  /// Writes every queued frame, then summary and footer, and joins the thread. Idempotent;
  /// throws mcap::McapError if writing failed.
  void close();

  [[nodiscard]] RecorderStats stats() const;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  struct Pending {
    SharedBuffer frame;
    double sim_time = 0;
    std::int64_t wall_ns = 0;
  };
  void run();

  std::filesystem::path path_;
  RecorderOptions options_;
  mcap::RecordingWriter writer_;
  mutable std::mutex mutex_;
  std::condition_variable queue_changed_;
  std::deque<Pending> queue_;
  bool closing_ = false;
  bool closed_ = false;
  RecorderStats stats_;
  std::thread thread_;
};

}  // namespace fluidcast
