#include "net/broadcaster.hpp"

#include <algorithm>

namespace fluidcast::net {

SceneInfoData Broadcaster::scene_info() const {
  const std::lock_guard lock(mutex_);
  return scene_;
}

void Broadcaster::set_scene_info(SceneInfoData scene) {
  const std::lock_guard lock(mutex_);
  scene_ = std::move(scene);
}

void Broadcaster::subscribe(const std::shared_ptr<FrameSink>& sink) {
  const std::lock_guard lock(mutex_);
  lossy_.push_back(sink);
  if (sink->wants_speed()) ++speed_wanted_;
  if (latest_) sink->on_frame(*latest_);
}

void Broadcaster::unsubscribe(const FrameSink* sink) {
  const std::lock_guard lock(mutex_);
  const auto before = lossy_.size();
  std::erase_if(lossy_, [sink](const std::weak_ptr<FrameSink>& w) {
    const auto s = w.lock();
    return s == nullptr || s.get() == sink;
  });
  // Recount: expired sinks are removed here as well.
  if (lossy_.size() != before) {
    speed_wanted_ = 0;
    for (const auto& w : lossy_)
      if (const auto s = w.lock(); s && s->wants_speed()) ++speed_wanted_;
  }
  std::erase_if(lossless_, [sink](const std::shared_ptr<FrameSink>& s) { return s.get() == sink; });
}

void Broadcaster::add_lossless(std::shared_ptr<FrameSink> sink) {
  const std::lock_guard lock(mutex_);
  lossless_.push_back(std::move(sink));
}

bool Broadcaster::any_wants_speed() const {
  const std::lock_guard lock(mutex_);
  if (speed_wanted_ > 0) return true;
  return std::any_of(lossless_.begin(), lossless_.end(),
                     [](const auto& s) { return s->wants_speed(); });
}

void Broadcaster::publish(const EncodedFrame& frame) {
  std::vector<std::shared_ptr<FrameSink>> lossless;
  {
    const std::lock_guard lock(mutex_);
    publish_to_lossy_locked(frame);
    lossless = lossless_;
  }
  for (const auto& sink : lossless) sink->on_frame(frame);
}

void Broadcaster::publish_preview(const EncodedFrame& frame) {
  const std::lock_guard lock(mutex_);
  publish_to_lossy_locked(frame);
}

void Broadcaster::publish_to_lossy_locked(const EncodedFrame& frame) {
  latest_ = frame;
  for (const auto& w : lossy_)
    if (const auto sink = w.lock()) sink->on_frame(frame);
}

std::optional<EncodedFrame> Broadcaster::latest_frame() const {
  const std::lock_guard lock(mutex_);
  return latest_;
}

std::size_t Broadcaster::subscriber_count() const {
  const std::lock_guard lock(mutex_);
  return lossy_.size();
}

}  // namespace fluidcast::net
