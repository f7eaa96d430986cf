// The latest-frame mailbox: each frame is seen at most once, in order, never torn, and the
// reader ends with the last frame the writer published.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "net/frame_mailbox.hpp"

namespace fluidcast::client {
namespace {

ReceivedFrame frame_with(std::uint64_t sequence) {
  // The payload repeats the sequence so that a torn or mixed-up slot would show.
  std::vector<std::uint8_t> bytes(64, static_cast<std::uint8_t>(sequence & 0xff));
  return {std::make_shared<const Buffer>(std::move(bytes)), static_cast<std::int64_t>(sequence),
          sequence};
}

TEST(FrameMailbox, EmptyUntilPublishedAndEachFrameOnce) {
  FrameMailbox mailbox;
  EXPECT_FALSE(mailbox.take().has_value());
  mailbox.publish(frame_with(1));
  const auto first = mailbox.take();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->sequence, 1u);
  EXPECT_FALSE(mailbox.take().has_value());
}

TEST(FrameMailbox, ReaderGetsTheNewestOfSeveral) {
  FrameMailbox mailbox;
  for (std::uint64_t s = 1; s <= 5; ++s) mailbox.publish(frame_with(s));
  const auto got = mailbox.take();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->sequence, 5u);
  EXPECT_FALSE(mailbox.take().has_value());
}

// Every frame replaced before the reader took it is counted, and only those: what a client that
// draws slower than frames arrive never showed.
TEST(FrameMailbox, CountsTheFramesReplacedBeforeTheyWereTaken) {
  FrameMailbox mailbox;
  EXPECT_EQ(mailbox.replaced(), 0u);
  for (std::uint64_t s = 1; s <= 5; ++s) mailbox.publish(frame_with(s));
  EXPECT_EQ(mailbox.replaced(), 4u);  // 1..4 never taken
  ASSERT_TRUE(mailbox.take().has_value());
  mailbox.publish(frame_with(6));
  EXPECT_EQ(mailbox.replaced(), 4u);  // 5 was taken; 6 waits
  ASSERT_EQ(mailbox.take()->sequence, 6u);
  mailbox.publish(frame_with(7));
  mailbox.publish(frame_with(8));
  EXPECT_EQ(mailbox.replaced(), 5u);  // 7
}

TEST(FrameMailbox, ConcurrentWriterAndReaderSeeIncreasingIntactFrames) {
  FrameMailbox mailbox;
  constexpr std::uint64_t kFrames = 20000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t s = 1; s <= kFrames; ++s) mailbox.publish(frame_with(s));
    done = true;
  });
  std::uint64_t last = 0;
  std::uint64_t taken = 0;
  bool intact = true;
  for (;;) {
    const bool finished = done.load();
    if (auto f = mailbox.take()) {
      EXPECT_GT(f->sequence, last);
      last = f->sequence;
      ++taken;
      for (const auto b : f->buffer->bytes()) intact = intact && b == (f->sequence & 0xff);
    } else if (finished) {
      break;
    }
  }
  writer.join();
  EXPECT_TRUE(intact);
  EXPECT_EQ(last, kFrames);
  EXPECT_GE(taken, 1u);
}

}  // namespace
}  // namespace fluidcast::client
