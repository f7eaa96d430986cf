#include "sources/replay_source.hpp"

#include <chrono>

#include "mcap/mcap_error.hpp"
#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"

namespace fluidcast::sources {

ReplaySource::ReplaySource(const std::filesystem::path& path, ReplayOptions options)
    : reader_(std::make_unique<mcap::RecordingReader>(path)),
      cursor_(std::make_unique<mcap::ReplayCursor>(*reader_)),
      options_(options) {
  if (reader_->frame_count() == 0)
    throw mcap::McapError(path.string() + ": the recording holds no complete frame");
  info_ = reader_->scene_info();
  info_.source = wire::Source::Replay;
  info_.start_time = reader_->start_time();
  info_.end_time = reader_->end_time();
  reset();
}

net::EncodedFrame ReplaySource::next_frame(const net::FrameRequest& /*request*/) {
  auto recorded = cursor_->next();
  if (!recorded && options_.loop) {
    cursor_->seek(options_.start_time);
    recorded = cursor_->next();
  }
  net::EncodedFrame frame;
  if (!recorded) return frame;  // finished(): the loop stops before asking again
  const auto started = std::chrono::steady_clock::now();
  const auto* message = message_root(recorded->message->bytes());
  frame.sequence = message->payload_as_Frame()->sequence();
  frame.sim_time = recorded->sim_time;
  // Stamped with the time it is sent, as a live frame is: a client's latency is the network's.
  frame.plain = with_send_time(recorded->message, wall_clock_ns());
  sim_time_ = frame.sim_time;
  frame.encode_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return frame;
}

std::optional<net::EncodedFrame> ReplaySource::initial_frame(const net::FrameRequest& request) {
  if (cursor_->at_end()) return std::nullopt;
  auto frame = next_frame(request);
  if (!frame.plain) return std::nullopt;
  return frame;
}

void ReplaySource::reset() {
  cursor_->seek(options_.start_time);
  sim_time_ = reader_->frame_time(cursor_->position());
}

bool ReplaySource::seek(double sim_time) {
  cursor_->seek(sim_time);
  sim_time_ = reader_->frame_time(cursor_->position());
  return true;
}

bool ReplaySource::finished() const { return !options_.loop && cursor_->at_end(); }

}  // namespace fluidcast::sources
