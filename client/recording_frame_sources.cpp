#include "recording_frame_sources.hpp"

#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "protocol/message_parser.hpp"
#include "stream_frame_source.hpp"

namespace fluidcast::client {

ReplayFrameSource::ReplayFrameSource(const std::filesystem::path& path, bool paced)
    : name_(path.string()), reader_(path), scene_(reader_.scene_info()), paced_(paced) {
  scene_.source = wire::Source::Replay;
  scene_.start_time = reader_.start_time();
  scene_.end_time = reader_.end_time();
  // Paced, this source answers control itself.
  scene_.control_allowed = paced;
  for (const auto& warning : reader_.warnings()) spdlog::warn("{}: {}", name_, warning);
  anchor(scene_.start_time);
  if (reader_.frame_count() > 0) forced_ = 0;  // the first frame at once
}

render::FrameInput ReplayFrameSource::read(std::size_t index) {
  mcap::RecordedFrame recorded = reader_.read_frame(index);
  render::FrameInput input;
  input.scene = scene_;
  input.frame = message_root(recorded.message->bytes())->payload_as_Frame();
  input.bytes = std::move(recorded.message);
  input.index = index;
  next_ = index + 1;
  ++delivered_;
  shown_time_ = recorded.sim_time;
  return input;
}

std::optional<render::FrameInput> ReplayFrameSource::read_readable(std::size_t index) {
  const std::size_t count = reader_.frame_count();
  const std::size_t first = index;
  std::string damage;
  for (; index < count; ++index) {
    try {
      auto input = read(index);
      if (index > first)
        spdlog::warn("{}: skipped frames {}..{} ({} frames), which do not read back: {}", name_, first, index - 1,
                     index - first, damage);
      return input;
    } catch (const std::exception& e) {
      if (damage.empty()) damage = e.what();
      ++skipped_;
    }
  }
  if (index > first)
    spdlog::warn("{}: skipped frames {}..{} to the end ({} frames), which do not read back: {}", name_, first,
                 count - 1, count - first, damage);
  next_ = count;
  return std::nullopt;
}

std::uint64_t ReplayFrameSource::check_passed_over(std::size_t first, std::size_t end) {
  std::uint64_t unreadable = 0;
  const std::size_t shown_chunk = reader_.chunk_of(end);
  for (std::size_t k = first; k < end;) {
    const std::size_t chunk = reader_.chunk_of(k);
    std::size_t last = k;
    while (last + 1 < end && reader_.chunk_of(last + 1) == chunk) ++last;
    if (chunk != shown_chunk) {
      try {
        (void)reader_.read_frame(k);
      } catch (const std::exception& e) {
        unreadable += last - k + 1;
        skipped_ += last - k + 1;
        spdlog::warn("{}: skipped frames {}..{} ({} frames), which do not read back: {}", name_, k, last,
                     last - k + 1, e.what());
      }
    }
    k = last + 1;
  }
  return unreadable;
}

double ReplayFrameSource::play_time(Clock::time_point now) const {
  return anchor_time_ + speed_ * std::chrono::duration<double>(now - anchor_wall_).count();
}

void ReplayFrameSource::anchor(double sim_time) {
  anchor_time_ = sim_time;
  anchor_wall_ = Clock::now();
}

std::optional<render::FrameInput> ReplayFrameSource::poll() {
  const std::size_t count = reader_.frame_count();
  if (!paced_) {
    if (next_ >= count) return std::nullopt;
    return read_readable(next_);
  }
  if (forced_) {
    const std::size_t index = *forced_;
    forced_.reset();
    return read_readable(index);
  }
  if (paused_ || next_ >= count) return std::nullopt;
  // The newest frame due by now; frames the render loop was too slow for are skipped, as a
  // server's latest-frame mailbox would.
  const double now = play_time(Clock::now());
  if (reader_.frame_time(next_) > now) return std::nullopt;
  std::size_t index = next_;
  while (index + 1 < count && reader_.frame_time(index + 1) <= now) ++index;
  passed_over_ += index - next_ - check_passed_over(next_, index);
  auto input = read_readable(index);
  if (next_ >= count) {
    // The end: stay on the last frame, and say so as a Pause answer no request asked for (id 0).
    paused_ = true;
    anchor(shown_time_);
    last_reply_ = render::ControlReply{0, wire::ControlAction::Pause, shown_time_, true, speed_};
    ++replies_;
  }
  return input;
}

std::uint32_t ReplayFrameSource::control(wire::ControlAction action, double value) {
  if (!paced_) return 0;
  const std::uint32_t id = next_request_++;
  const std::size_t count = reader_.frame_count();
  bool accepted = true;
  switch (action) {
    case wire::ControlAction::Pause:
      paused_ = true;
      anchor(shown_time_);
      break;
    case wire::ControlAction::Resume:
      // Resumed at the end: from the start, unless a seek (not shown yet) chose where.
      if (!forced_ && next_ >= count && count > 0) forced_ = 0;
      paused_ = false;
      // From the frame a seek chose, else from the one on screen.
      anchor(forced_ ? reader_.frame_time(*forced_) : shown_time_);
      break;
    case wire::ControlAction::Step:
      paused_ = true;
      // After a seek its frame is the step; else the next one.
      if (!forced_ && next_ < count) forced_ = next_;
      break;
    case wire::ControlAction::Reset:
      if (count > 0) forced_ = 0;
      anchor(scene_.start_time);
      break;
    case wire::ControlAction::Seek:
      if (count > 0 && std::isfinite(value)) {
        forced_ = reader_.seek(value);
        anchor(reader_.frame_time(*forced_));
      } else {
        accepted = false;
        last_refusal_ = "seek to a time that is not a number";
      }
      break;
    case wire::ControlAction::SetSpeed:
      if (value >= 0.01 && value <= 64) {
        anchor(play_time(Clock::now()));
        speed_ = value;
      } else {
        accepted = false;
        last_refusal_ = fmt::format("speed {} is outside 0.01 to 64", value);
      }
      break;
    default:
      accepted = false;
      last_refusal_ = "unknown control action";
      break;
  }
  if (!accepted) {
    ++refusals_;
    return id;
  }
  // What the frame on screen will be once the next poll has run.
  const double sim_time = forced_ ? reader_.frame_time(*forced_) : shown_time_;
  last_reply_ = render::ControlReply{id, action, sim_time, paused_, speed_};
  ++replies_;
  return id;
}

render::SourceReport ReplayFrameSource::report() const {
  render::SourceReport r;
  r.status = status();
  r.frames_received = delivered_;
  r.frames_unreadable = skipped_;
  r.frames_skipped = passed_over_;
  r.control_replies = replies_;
  r.last_reply = last_reply_;
  r.control_refusals = refusals_;
  r.last_refusal = last_refusal_;
  return r;
}

std::string ReplayFrameSource::status() const {
  return fmt::format("replaying {} (frame {} of {})", std::filesystem::path(name_).filename().string(), next_,
                     reader_.frame_count());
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
