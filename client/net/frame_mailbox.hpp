#pragma once
/// The latest-frame mailbox between the client's I/O thread and the render loop: a triple
/// buffer. The network writes one slot, the renderer reads another, the third is the hand-over;
/// neither side ever waits for the other, and the renderer sees each frame at most once.

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>

#include "protocol/buffer.hpp"
#include "fluidcast/fluidcast_generated.h"

namespace fluidcast::client {

/// One received Frame message, verified, with the time it arrived.
struct ReceivedFrame {
  /// The whole size-prefixed message.
  SharedBuffer buffer;
  /// Client wall clock when the message was complete, ns since the Unix epoch.
  std::int64_t receive_time_ns = 0;
  std::uint64_t sequence = 0;
  /// Frames this client received before this one (since start(), reconnections included).
  std::uint64_t index = 0;
  /// The Frame table inside `buffer`.
  [[nodiscard]] const wire::Frame* frame() const;
};

/// Single-producer single-consumer latest-value slot, lock-free.
class FrameMailbox {
 public:
  /// Writer side (I/O thread): replaces whatever was not taken yet. Never blocks.
  void publish(ReceivedFrame frame);
  /// Reader side (render loop): the newest frame published since the last take(), or nothing.
  /// Never blocks.
  [[nodiscard]] std::optional<ReceivedFrame> take();
  /// Frames replaced by a newer one before the reader took them (the reader slower than the
  /// writer): frames that arrived and were never shown. Any thread.
  [[nodiscard]] std::uint64_t replaced() const { return replaced_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  std::array<ReceivedFrame, 3> slots_;
  /// Index of the hand-over slot, plus kFresh when it holds a frame not yet taken.
  std::atomic<std::uint8_t> middle_{1};
  std::atomic<std::uint64_t> replaced_{0};
  std::uint8_t back_ = 0;   // writer's slot
  std::uint8_t front_ = 2;  // reader's slot
};

}  // namespace fluidcast::client
