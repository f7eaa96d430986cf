#include "recording_frame_sources.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "protocol/message_parser.hpp"
#include "stream_frame_source.hpp"

namespace fluidcast::client {

ReplayFrameSource::ReplayFrameSource(const std::filesystem::path& path)
    : name_(path.string()), reader_(path), scene_(reader_.scene_info()) {
  scene_.source = wire::Source::Replay;
  scene_.start_time = reader_.start_time();
  scene_.end_time = reader_.end_time();
  for (const auto& warning : reader_.warnings()) spdlog::warn("{}: {}", name_, warning);
}

std::optional<render::FrameInput> ReplayFrameSource::poll() {
  if (next_ >= reader_.frame_count()) return std::nullopt;
  mcap::RecordedFrame recorded = reader_.read_frame(next_++);
  render::FrameInput input;
  input.scene = scene_;
  input.frame = message_root(recorded.message->bytes())->payload_as_Frame();
  input.bytes = std::move(recorded.message);
  return input;
}

std::string ReplayFrameSource::status() const {
  return fmt::format("replaying {} (frame {} of {})", name_, next_, reader_.frame_count());
}

RecordingTap::RecordingTap(std::unique_ptr<render::FrameSource> inner, std::filesystem::path path,
                           mcap::RecordingOptions options)
    : inner_(std::move(inner)), path_(std::move(path)), options_(options) {
  stream_ = dynamic_cast<StreamFrameSource*>(inner_.get());
  if (stream_ != nullptr)
    stream_->client().set_frame_tap([this](const ReceivedFrame& frame, const SceneInfoData& scene) {
      const auto* f = frame.frame();
      if (f != nullptr) record(frame.buffer->bytes(), f->sim_time(), scene);
    });
}

RecordingTap::~RecordingTap() {
  // No tap call may run while the file closes.
  if (stream_ != nullptr) stream_->client().set_frame_tap({});
  const std::lock_guard lock(mutex_);
  if (!writer_) return;
  try {
    writer_->close();
  } catch (const std::exception& e) {
    spdlog::error("{}: closing the recording failed: {}", path_.string(), e.what());
  }
}

void RecordingTap::record(std::span<const std::uint8_t> bytes, double sim_time, const SceneInfoData& scene) {
  const std::lock_guard lock(mutex_);
  if (failed_) return;
  try {
    if (!writer_) writer_.emplace(path_, scene, options_);
    writer_->write_frame(bytes, sim_time, wall_clock_ns());
  } catch (const std::exception& e) {
    // Said once, loudly; the frames so far stay readable (fluidcast-rec recover).
    failed_ = true;
    spdlog::error("{}: recording stopped after {} frames: {}", path_.string(), writer_ ? writer_->frames() : 0,
                  e.what());
  }
}

std::uint64_t RecordingTap::frames_recorded() const {
  const std::lock_guard lock(mutex_);
  return writer_ ? writer_->frames() : 0;
}

std::optional<render::FrameInput> RecordingTap::poll() {
  auto input = inner_->poll();
  if (!input || input->frame == nullptr || stream_ != nullptr) return input;
  record(input->bytes->bytes(), input->frame->sim_time(), input->scene);
  return input;
}

}  // namespace fluidcast::client
