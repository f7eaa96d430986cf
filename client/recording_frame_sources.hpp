#pragma once
/// Recordings on the client side: render a recording straight from its file (no server), and
/// tap any frame source to record exactly the frames the client received.

#include <chrono>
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

/// A recording straight from its file. Unpaced (the headless client): every frame in order, as
/// fast as the render loop asks, since an off-screen render of a recording should take as long
/// as rendering takes. Paced (the viewer): the frame due at the recording's own times (times a
/// speed), with pause, resume, step, seek, reset and speed answered here as a replay server
/// would answer them; at the end it pauses on the last frame.
class ReplayFrameSource final : public render::FrameSource {
 public:
  /// Opens the recording; throws mcap::McapError naming the file when it is unusable.
  explicit ReplayFrameSource(const std::filesystem::path& path, bool paced = false);

  [[nodiscard]] std::optional<render::FrameInput> poll() override;
  /// Unpaced: frames are left. Paced: not paused on the last frame (a seek, reset or resume
  /// there brings it back).
  [[nodiscard]] bool alive() const override {
    if (!paced_) return next_ < reader_.frame_count();
    return forced_.has_value() || !paused_ || next_ < reader_.frame_count();
  }
  [[nodiscard]] std::string status() const override;
  [[nodiscard]] render::SourceReport report() const override;
  std::uint32_t control(wire::ControlAction action, double value = 0) override;

 private:
  using Clock = std::chrono::steady_clock;
  /// The recording's time now (paced).
  [[nodiscard]] double play_time(Clock::time_point now) const;
  void anchor(double sim_time);
  [[nodiscard]] render::FrameInput read(std::size_t index);
  /// The first frame from `index` on that reads back: a damaged chunk's frames are skipped with
  /// one warning naming the file, the frames and the damage (the replay goes on past it, as
  /// `fluidcast-rec recover` would keep what is whole). Nothing at the end of the recording.
  [[nodiscard]] std::optional<render::FrameInput> read_readable(std::size_t index);
  /// Paced: the frames [first, end) the clock jumped over before frame `end` is shown. Each chunk
  /// among them that `end`'s own read does not load is read once, so that damage the replay
  /// passes over is found and said as it is where the replay reads (a viewer too slow for the
  /// frames skipped a damaged chunk in silence). Returns the frames found unreadable.
  std::uint64_t check_passed_over(std::size_t first, std::size_t end);

  std::string name_;
  mcap::RecordingReader reader_;
  SceneInfoData scene_;
  std::size_t next_ = 0;
  std::uint64_t delivered_ = 0;
  /// Frames skipped as unreadable (damaged chunks).
  std::uint64_t skipped_ = 0;
  /// Paced: frames past due that poll() jumped over (the render loop was too slow for them).
  std::uint64_t passed_over_ = 0;

  bool paced_ = false;
  bool paused_ = false;
  double speed_ = 1;
  /// Paced: play_time = anchor_time_ + speed_ * (now - anchor_wall_).
  double anchor_time_ = 0;
  Clock::time_point anchor_wall_;
  /// A frame to hand out on the next poll whatever the clock says (after a step or a seek).
  std::optional<std::size_t> forced_;
  double shown_time_ = 0;
  std::uint32_t next_request_ = 1;
  std::uint64_t replies_ = 0;
  std::uint64_t refusals_ = 0;
  std::optional<render::ControlReply> last_reply_;
  std::string last_refusal_;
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
  /// The tapped source's counts and controls: recording changes neither what was received nor
  /// what the server may be asked.
  [[nodiscard]] render::SourceReport report() const override { return inner_->report(); }
  std::uint32_t control(wire::ControlAction action, double value = 0) override { return inner_->control(action, value); }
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
