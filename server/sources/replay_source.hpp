#pragma once
/// The replay frame source: streams a recording's frames to the broadcaster as they were recorded
/// (recorded sequence numbers, times and particles, byte for byte) except for the send time,
/// which is when the replay sends them, so that a client's latency is the network's. Clients
/// cannot tell a replay from a live run except by SceneInfo.source. Seek, reset and looping work
/// (the frame loop's stream index keeps every subscriber fed when the sequence goes back);
/// pacing is the FrameLoop's, at the recorded frame rate.

#include <filesystem>
#include <memory>
#include <optional>

#include "mcap/recording_reader.hpp"
#include "net/frame_source.hpp"

namespace fluidcast::sources {

/// Options of a replay.
struct ReplayOptions {
  /// Simulated time to start at (and to go back to on reset / loop), s.
  double start_time = 0;
  /// Start again at start_time after the last frame instead of finishing.
  bool loop = false;
};

/// A net::FrameSource that plays a recording.
class ReplaySource final : public net::FrameSource {
 public:
  /// Opens and indexes the recording; throws mcap::McapError naming the file when unusable.
  ReplaySource(const std::filesystem::path& path, ReplayOptions options);

  [[nodiscard]] SceneInfoData scene_info() const override { return info_; }
  /// The next recorded frame, unchanged (the request's sequence is not used: a replay keeps the
  /// recorded numbering). Variants with speed exist only if they were recorded.
  [[nodiscard]] net::EncodedFrame next_frame(const net::FrameRequest& request) override;
  /// The first recorded frame, at once (the frame loop previews it to the clients, paused or not;
  /// the next frame is the second): a replay started --paused shows its scene and picture, and a
  /// controller can resume or step from there.
  [[nodiscard]] std::optional<net::EncodedFrame> initial_frame(const net::FrameRequest& request) override;
  [[nodiscard]] double sim_time() const override { return sim_time_; }
  void reset() override;
  bool seek(double sim_time) override;
  [[nodiscard]] bool finished() const override;

  [[nodiscard]] std::size_t frame_count() const { return reader_->frame_count(); }
  [[nodiscard]] std::size_t position() const { return cursor_->position(); }

 private:
  std::unique_ptr<mcap::RecordingReader> reader_;
  std::unique_ptr<mcap::ReplayCursor> cursor_;
  ReplayOptions options_;
  SceneInfoData info_;
  double sim_time_ = 0;
};

}  // namespace fluidcast::sources
