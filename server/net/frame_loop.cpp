#include "net/frame_loop.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>

namespace fluidcast::net {

using Clock = std::chrono::steady_clock;

FrameLoop::FrameLoop(FrameSource& source, Broadcaster& broadcaster, FrameLoopOptions options)
    : source_(source),
      broadcaster_(broadcaster),
      options_(options),
      frame_interval_(1.0 / std::max(1e-3, static_cast<double>(source.scene_info().frame_rate))),
      paused_(options.start_paused),
      speed_(options.speed > 0 ? options.speed : 1.0) {
  counters_.paused = paused_;
}

FrameLoop::~FrameLoop() { stop(); }

void FrameLoop::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { run(); });
}

void FrameLoop::stop() {
  {
    const std::lock_guard lock(mutex_);
    stop_requested_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FrameLoop::control(const ControlRequest& request, ControlDone done) {
  {
    const std::lock_guard lock(mutex_);
    commands_.emplace_back(request, std::move(done));
  }
  wake_.notify_all();
}

ControlHandler FrameLoop::control_handler() {
  return [this](const ControlRequest& request, ControlDone done) {
    control(request, std::move(done));
  };
}

void FrameLoop::on_finished(std::function<void()> callback) {
  const std::lock_guard lock(mutex_);
  on_finished_ = std::move(callback);
}

std::string FrameLoop::failure() const {
  const std::lock_guard lock(mutex_);
  return failure_;
}

FrameLoopCounters FrameLoop::counters() const {
  const std::lock_guard lock(mutex_);
  return counters_;
}

void FrameLoop::produce_frame() {
  const auto started = Clock::now();
  const FrameRequest request{next_sequence_++, broadcaster_.any_wants_speed()};
  EncodedFrame frame = source_.next_frame(request);
  frame.stream_index = request.sequence;
  broadcaster_.publish(frame);
  const double busy = std::chrono::duration<double>(Clock::now() - started).count();
  const std::lock_guard lock(mutex_);
  ++counters_.frames;
  counters_.sim_advanced += frame_interval_;
  counters_.sim_time = frame.sim_time;
  counters_.encode_seconds += frame.encode_seconds;
  counters_.busy_seconds += busy;
}

bool FrameLoop::publish_initial_frame() {
  auto initial = source_.initial_frame({next_sequence_, broadcaster_.any_wants_speed()});
  if (!initial) return false;
  initial->stream_index = next_sequence_++;
  broadcaster_.publish_preview(*initial);
  const std::lock_guard lock(mutex_);
  counters_.sim_time = initial->sim_time;
  return true;
}

void FrameLoop::apply(const ControlRequest& request, const ControlDone& done) {
  ControlResult result;
  switch (request.action) {
    case wire::ControlAction::Pause:
      paused_ = true;
      break;
    case wire::ControlAction::Resume:
      paused_ = false;
      break;
    case wire::ControlAction::Step:
      paused_ = true;
      produce_frame();
      break;
    case wire::ControlAction::Reset:
      source_.reset();
      // Paused, the clients see the state it went back to at once, not at the next step (the
      // panel said t 0 while the picture kept the old state). A source without an initial frame
      // shows it at the next step, as before.
      if (paused_) publish_initial_frame();
      break;
    case wire::ControlAction::Seek:
      if (!source_.seek(request.seek_time)) {
        result.accepted = false;
        result.error = "this frame source cannot seek";
      }
      break;
    case wire::ControlAction::SetSpeed:
      // NaN fails both comparisons and is refused with the rest.
      if (!(request.speed >= kMinSpeed && request.speed <= kMaxSpeed)) {
        result.accepted = false;
        result.error = fmt::format("speed {} is outside {} to {}", request.speed, kMinSpeed, kMaxSpeed);
      } else {
        speed_ = request.speed;
      }
      break;
    default:
      result.accepted = false;
      result.error = "unknown control action";
      break;
  }
  result.sim_time = source_.sim_time();
  result.paused = paused_;
  result.speed = speed_;
  {
    const std::lock_guard lock(mutex_);
    counters_.paused = paused_;
    counters_.sim_time = result.sim_time;
  }
  if (done) done(result);
}

void FrameLoop::run() {
  // The state before the first step, at once: the first step of a large scene takes seconds.
  try {
    publish_initial_frame();
  } catch (const std::exception& e) {
    spdlog::warn("the initial frame could not be encoded: {}", e.what());
  }
  const auto interval_at = [this] {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(frame_interval_ / speed_));
  };
  auto interval = interval_at();
  auto deadline = Clock::now();
  bool waiting = options_.wait_for_clients > 0;
  if (waiting) spdlog::info("waiting for {} client(s) before the first step", options_.wait_for_clients);
  for (;;) {
    if (waiting && broadcaster_.subscriber_count() >= options_.wait_for_clients) {
      waiting = false;
      deadline = Clock::now();
      spdlog::info("{} client(s) joined: starting", broadcaster_.subscriber_count());
    }
    std::deque<std::pair<ControlRequest, ControlDone>> commands;
    {
      std::unique_lock lock(mutex_);
      if (waiting) {
        // Joins are not signalled here: look again every 10 ms.
        wake_.wait_for(lock, std::chrono::milliseconds(10), [&] { return stop_requested_ || !commands_.empty(); });
        if (stop_requested_) return;
        commands.swap(commands_);
      } else {
        const auto ready = [&] {
          if (stop_requested_ || !commands_.empty()) return true;
          if (paused_) return false;
          return options_.pacing == Pacing::max || Clock::now() >= deadline;
        };
        if (paused_ || options_.pacing == Pacing::max)
          wake_.wait(lock, ready);
        else
          wake_.wait_until(lock, deadline, ready);
        if (stop_requested_) return;
        commands.swap(commands_);
      }
    }
    if (!commands.empty()) {
      const bool was_paused = paused_;
      const double was_speed = speed_;
      for (const auto& [request, done] : commands) apply(request, done);
      if (was_paused && !paused_) deadline = Clock::now();
      if (speed_ != was_speed) {
        // The next frame comes one new interval after the last one, not after the old one.
        const auto next = interval_at();
        deadline += next - interval;
        interval = next;
      }
      continue;
    }
    if (waiting) continue;
    if (paused_ || (options_.pacing == Pacing::realtime && Clock::now() < deadline)) continue;

    const bool duration_over =
        options_.duration > 0 && source_.sim_time() + 0.5 * frame_interval_ >= options_.duration;
    if (duration_over || source_.finished()) {
      if (!options_.loop) {
        std::function<void()> finished;
        {
          const std::lock_guard lock(mutex_);
          counters_.finished = true;
          finished = on_finished_;
        }
        if (finished) finished();
        return;
      }
      source_.reset();
    }
    try {
      produce_frame();
    } catch (const std::exception& e) {
      // The source cannot go on (--strict saw a stability event, a replay's file went bad):
      // the frames so far are out, this one is not; the owner shuts down and reports it.
      std::function<void()> finished;
      {
        const std::lock_guard lock(mutex_);
        failure_ = e.what();
        counters_.finished = true;
        finished = on_finished_;
      }
      if (finished) finished();
      return;
    }
    deadline += interval;
    // Behind by more than a frame: do not burst to catch up, the real-time factor shows it.
    if (const auto now = Clock::now(); deadline + interval < now) deadline = now;
  }
}

}  // namespace fluidcast::net
