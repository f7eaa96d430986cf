#include "recording_frame_sources.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "protocol/message_parser.hpp"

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
    : inner_(std::move(inner)), path_(std::move(path)), options_(options) {}

RecordingTap::~RecordingTap() {
  if (!writer_) return;
  try {
    writer_->close();
  } catch (const std::exception& e) {
    spdlog::error("{}: closing the recording failed: {}", path_.string(), e.what());
  }
}

std::optional<render::FrameInput> RecordingTap::poll() {
  auto input = inner_->poll();
  if (!input || input->frame == nullptr) return input;
  if (!writer_) writer_.emplace(path_, input->scene, options_);
  writer_->write_frame(input->bytes->bytes(), input->frame->sim_time(), wall_clock_ns());
  return input;
}

}  // namespace fluidcast::client
