#pragma once
/// Hands every frame from the simulation thread to every subscriber, and keeps the scene info
/// and the latest frame so that a late joiner starts at once.

#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "net/frame_source.hpp"

namespace fluidcast::net {

/// Something that receives frames from the Broadcaster.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  /// Called on the simulation thread. Lossy sinks must return at once (queue and drop);
  /// lossless sinks may block, which slows the simulation (back-pressure).
  virtual void on_frame(const EncodedFrame& frame) = 0;
  /// Whether this sink wants the variant with Extras::Speed.
  [[nodiscard]] virtual bool wants_speed() const = 0;
};

/// Fan-out of encoded frames: lossy sinks (sessions) and lossless sinks (the recorder).
class Broadcaster {
 public:
  explicit Broadcaster(SceneInfoData scene) : scene_(std::move(scene)) {}

  /// The scene info sent in Welcome.
  [[nodiscard]] SceneInfoData scene_info() const;
  void set_scene_info(SceneInfoData scene);

  /// Adds a lossy sink (a session). It gets the latest frame at once, then every new one, in
  /// increasing sequence, called while the broadcaster's lock is held (so it must not block nor
  /// call back into the broadcaster).
  void subscribe(const std::shared_ptr<FrameSink>& sink);
  /// Removes a sink (lossy or lossless); safe to call for a sink that is not subscribed.
  void unsubscribe(const FrameSink* sink);
  /// Adds a lossless sink, called synchronously from publish() on the simulation thread, outside
  /// the broadcaster's lock; it may block to apply back-pressure.
  void add_lossless(std::shared_ptr<FrameSink> sink);

  /// True when some subscriber wants the speed variant (the source then encodes it too).
  [[nodiscard]] bool any_wants_speed() const;
  /// Hands `frame` to every subscriber and keeps it as the latest frame. Simulation thread only.
  void publish(const EncodedFrame& frame);
  /// Hands `frame` to the lossy subscribers and keeps it as the latest frame, but not to the
  /// lossless sinks: a preview of the state before the first step, which a recording (of the
  /// stepped frames) does not hold. Simulation thread only.
  void publish_preview(const EncodedFrame& frame);
  /// The last published frame, if any.
  [[nodiscard]] std::optional<EncodedFrame> latest_frame() const;
  /// Number of lossy subscribers.
  [[nodiscard]] std::size_t subscriber_count() const;

 private:
  // Keeps `frame` as the latest and hands it to the lossy sinks; mutex_ held.
  void publish_to_lossy_locked(const EncodedFrame& frame);

  mutable std::mutex mutex_;
  SceneInfoData scene_;
  std::optional<EncodedFrame> latest_;
  std::vector<std::weak_ptr<FrameSink>> lossy_;
  std::vector<std::shared_ptr<FrameSink>> lossless_;
  std::size_t speed_wanted_ = 0;
};

}  // namespace fluidcast::net
