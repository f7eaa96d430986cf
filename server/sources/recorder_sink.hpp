#pragma once
/// The recorder as one more broadcaster subscriber: lossless, so every frame the simulation
/// emits reaches the file; when the disk falls behind it blocks the simulation thread
/// (back-pressure) and counts how long, so the server's stats can say recording slowed the run.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>

#include "net/broadcaster.hpp"
#include "recording/frame_recorder.hpp"

namespace fluidcast::sources {

/// A lossless net::FrameSink writing every frame to a FrameRecorder.
class RecorderSink final : public net::FrameSink {
 public:
  RecorderSink(const std::filesystem::path& path, const SceneInfoData& scene, RecorderOptions options);

  void on_frame(const net::EncodedFrame& frame) override;
  [[nodiscard]] bool wants_speed() const override { return false; }

  /// Writes what is queued, the summary and the footer. Throws mcap::McapError on failure.
  void close() { recorder_.close(); }
  [[nodiscard]] RecorderStats stats() const { return recorder_.stats(); }

 private:
  FrameRecorder recorder_;
};

}  // namespace fluidcast::sources
