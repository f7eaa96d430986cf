#include "net/frame_mailbox.hpp"

#include <utility>

#include "protocol/message_parser.hpp"

namespace fluidcast::client {

const wire::Frame* ReceivedFrame::frame() const {
  if (!buffer) return nullptr;
  return message_root(buffer->bytes())->payload_as_Frame();
}

void FrameMailbox::publish(ReceivedFrame frame) {
  slots_[back_] = std::move(frame);
  const std::uint8_t previous = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh),
                                                 std::memory_order_acq_rel);
  back_ = static_cast<std::uint8_t>(previous & kIndexMask);
  if ((previous & kFresh) != 0) replaced_.fetch_add(1, std::memory_order_relaxed);
}

std::optional<ReceivedFrame> FrameMailbox::take() {
  if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return std::nullopt;
  const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
  front_ = static_cast<std::uint8_t>(previous & kIndexMask);
  return std::move(slots_[front_]);
}

}  // namespace fluidcast::client
