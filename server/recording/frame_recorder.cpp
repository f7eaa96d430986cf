#include "recording/frame_recorder.hpp"

#include <fmt/format.h>

#include "mcap/mcap_error.hpp"

namespace fluidcast {

namespace {

mcap::RecordingOptions recording_options(const RecorderOptions& o) {
  mcap::RecordingOptions r;
  r.compression = o.compression;
  r.chunk_target_bytes = o.chunk_target_bytes;
  r.compression_level = o.compression_level;
  r.chunk_seconds = o.chunk_seconds;
  return r;
}

}  // namespace

FrameRecorder::FrameRecorder(const std::filesystem::path& path, const SceneInfoData& scene, RecorderOptions options)
    : path_(path), options_(options), writer_(path, scene, recording_options(options)) {
  if (options_.queue_frames == 0) options_.queue_frames = 1;
  thread_ = std::thread([this] { run(); });
}

FrameRecorder::~FrameRecorder() {
  try {
    close();
  } catch (const mcap::McapError&) {
    // Already recorded in stats_.error; a destructor must not throw.
  }
}

std::chrono::nanoseconds FrameRecorder::push(SharedBuffer frame, double sim_time, std::int64_t wall_ns) {
  std::unique_lock lock(mutex_);
  if (!stats_.error.empty()) throw mcap::McapError(fmt::format("{}: recording failed: {}", path_.string(), stats_.error));
  if (closing_) throw mcap::McapError(fmt::format("{}: push after close", path_.string()));
  std::chrono::nanoseconds waited{0};
  if (queue_.size() >= options_.queue_frames) {
    const auto start = std::chrono::steady_clock::now();
    queue_changed_.wait(lock, [&] { return queue_.size() < options_.queue_frames || !stats_.error.empty(); });
    waited = std::chrono::steady_clock::now() - start;
    ++stats_.pushes_waited;
    stats_.total_wait += waited;
    stats_.max_wait = std::max(stats_.max_wait, waited);
    if (!stats_.error.empty()) throw mcap::McapError(fmt::format("{}: recording failed: {}", path_.string(), stats_.error));
  }
  queue_.push_back(Pending{std::move(frame), sim_time, wall_ns});
  ++stats_.frames_pushed;
  stats_.queue_high_water = std::max(stats_.queue_high_water, queue_.size());
  lock.unlock();
  queue_changed_.notify_all();
  return waited;
}

void FrameRecorder::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    queue_changed_.wait(lock, [&] { return !queue_.empty() || closing_; });
    if (queue_.empty() && closing_) break;
    Pending next = std::move(queue_.front());
    lock.unlock();
    std::string error;
    try {
      writer_.write_frame(next.frame->bytes(), next.sim_time, next.wall_ns);
    } catch (const mcap::McapError& e) {
      error = e.what();
    }
    lock.lock();
    queue_.pop_front();  // only now: the frame counts against the queue until it is written
    if (!error.empty()) {
      stats_.error = error;
      queue_.clear();
      queue_changed_.notify_all();
      break;
    }
    ++stats_.frames_written;
    stats_.chunks = writer_.stats().chunks;
    stats_.file_bytes = writer_.stats().file_bytes;
    stats_.uncompressed_bytes = writer_.stats().uncompressed_chunk_bytes;
    queue_changed_.notify_all();
  }
}

void FrameRecorder::close() {
  {
    std::lock_guard lock(mutex_);
    if (closed_) {
      if (!stats_.error.empty()) throw mcap::McapError(fmt::format("{}: recording failed: {}", path_.string(), stats_.error));
      return;
    }
    closing_ = true;
    closed_ = true;
  }
  queue_changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  if (stats_.error.empty()) {
    try {
      writer_.close();
    } catch (const mcap::McapError& e) {
      stats_.error = e.what();
    }
  }
  stats_.chunks = writer_.stats().chunks;
  stats_.file_bytes = writer_.stats().file_bytes;
  stats_.uncompressed_bytes = writer_.stats().uncompressed_chunk_bytes;
  if (!stats_.error.empty()) throw mcap::McapError(fmt::format("{}: recording failed: {}", path_.string(), stats_.error));
}

RecorderStats FrameRecorder::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace fluidcast
