#pragma once
/// Recordings on the client side: render a recording straight from its file (no server), and
/// tap any frame source to record exactly the frames the client received.

#include <filesystem>
#include <memory>
#include <mutex>
#include <span>
#include <optional>
#include <string>

#include "mcap/recording_reader.hpp"
#include "mcap/recording_writer.hpp"
#include "render/frame_source.hpp"

namespace fluidcast::client {

class StreamFrameSource;

/// Every frame of a recording, in order, as fast as the render loop asks (no pacing: an
/// off-screen render of a recording should take as long as rendering takes).
class ReplayFrameSource final : public render::FrameSource {
 public:
  /// Opens the recording; throws mcap::McapError naming the file when it is unusable.
  explicit ReplayFrameSource(const std::filesystem::path& path);

  [[nodiscard]] std::optional<render::FrameInput> poll() override;
  [[nodiscard]] bool alive() const override { return next_ < reader_.frame_count(); }
  [[nodiscard]] std::string status() const override;

 private:
  std::string name_;
  mcap::RecordingReader reader_;
  SceneInfoData scene_;
  std::size_t next_ = 0;
};

/// Passes frames through from another source and writes each one to a recording — the
/// headless client's `--record`, a tap on a remote stream. From a server it records every frame
/// the client receives (on the client's I/O thread, before the render loop's latest-frame
/// mailbox skips any); from other sources every frame polled. The file is opened with the first
/// frame's scene and closed (summary and footer) when the tap is destroyed.
class RecordingTap final : public render::FrameSource {
 public:
  RecordingTap(std::unique_ptr<render::FrameSource> inner, std::filesystem::path path,
               mcap::RecordingOptions options = {});
  ~RecordingTap() override;

  [[nodiscard]] std::optional<render::FrameInput> poll() override;
  [[nodiscard]] bool alive() const override { return inner_->alive(); }
  [[nodiscard]] std::string status() const override { return inner_->status(); }
  [[nodiscard]] std::uint64_t frames_recorded() const;

 private:
  void record(std::span<const std::uint8_t> bytes, double sim_time, const SceneInfoData& scene);

  std::unique_ptr<render::FrameSource> inner_;
  std::filesystem::path path_;
  mcap::RecordingOptions options_;
  /// The stream whose client feeds the tap directly (null for other sources).
  StreamFrameSource* stream_ = nullptr;
  mutable std::mutex mutex_;
  std::optional<mcap::RecordingWriter> writer_;
  bool failed_ = false;
};

}  // namespace fluidcast::client
