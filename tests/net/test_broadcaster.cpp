// The broadcaster: late joiners get the latest frame, lossless sinks get every frame, sinks get
// the variant (with or without speed) they asked for.
#include <gtest/gtest.h>

#include <vector>

#include "net/broadcaster.hpp"

namespace fluidcast::net {
namespace {

class RecordingSink final : public FrameSink {
 public:
  explicit RecordingSink(bool speed) : speed_(speed) {}
  void on_frame(const EncodedFrame& frame) override {
    sequences.push_back(frame.sequence);
    buffers.push_back(frame.variant(speed_));
  }
  [[nodiscard]] bool wants_speed() const override { return speed_; }
  std::vector<std::uint64_t> sequences;
  std::vector<SharedBuffer> buffers;

 private:
  bool speed_;
};

EncodedFrame frame(std::uint64_t sequence) {
  EncodedFrame f;
  f.sequence = sequence;
  f.plain = encode_bye("plain");
  f.with_speed = encode_bye("speed");
  return f;
}

TEST(Broadcaster, LateJoinerGetsTheLatestFrameAtOnce) {
  Broadcaster b(SceneInfoData{});
  b.publish(frame(1));
  b.publish(frame(2));
  auto late = std::make_shared<RecordingSink>(false);
  b.subscribe(late);
  ASSERT_EQ(late->sequences, std::vector<std::uint64_t>{2});
  b.publish(frame(3));
  EXPECT_EQ(late->sequences, (std::vector<std::uint64_t>{2, 3}));
}

TEST(Broadcaster, SpeedVariantOnlyForThoseWhoAsked) {
  Broadcaster b(SceneInfoData{});
  auto plain = std::make_shared<RecordingSink>(false);
  b.subscribe(plain);
  EXPECT_FALSE(b.any_wants_speed());
  auto speed = std::make_shared<RecordingSink>(true);
  b.subscribe(speed);
  EXPECT_TRUE(b.any_wants_speed());
  const auto f = frame(1);
  b.publish(f);
  EXPECT_EQ(plain->buffers.at(0), f.plain);
  EXPECT_EQ(speed->buffers.at(0), f.with_speed);
  b.unsubscribe(speed.get());
  EXPECT_FALSE(b.any_wants_speed());
  EXPECT_EQ(b.subscriber_count(), 1u);
}

TEST(Broadcaster, LosslessSinkGetsEveryFrameAndExpiredSinksAreSkipped) {
  Broadcaster b(SceneInfoData{});
  auto recorder = std::make_shared<RecordingSink>(false);
  b.add_lossless(recorder);
  {
    auto gone = std::make_shared<RecordingSink>(false);
    b.subscribe(gone);
  }
  for (std::uint64_t s = 1; s <= 100; ++s) b.publish(frame(s));
  ASSERT_EQ(recorder->sequences.size(), 100u);
  for (std::uint64_t s = 1; s <= 100; ++s) EXPECT_EQ(recorder->sequences[s - 1], s);
  b.unsubscribe(recorder.get());
  b.publish(frame(101));
  EXPECT_EQ(recorder->sequences.size(), 100u);
}

}  // namespace
}  // namespace fluidcast::net
