// The frame loop: sequences increase, control is applied between frames, duration ends it.
#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "net/frame_loop.hpp"
#include "net/synthetic_source.hpp"

namespace fluidcast::net {
namespace {

class CountingSink final : public FrameSink {
 public:
  void on_frame(const EncodedFrame& frame) override {
    const std::lock_guard lock(mutex);
    sequences.push_back(frame.sequence);
    times.push_back(frame.sim_time);
  }
  [[nodiscard]] bool wants_speed() const override { return false; }
  std::mutex mutex;
  std::vector<std::uint64_t> sequences;
  std::vector<double> times;
};

ControlResult apply(FrameLoop& loop, wire::ControlAction action) {
  std::promise<ControlResult> result;
  loop.control({action, 0, 0}, [&](const ControlResult& r) { result.set_value(r); });
  return result.get_future().get();
}

TEST(FrameLoop, MaxPaceDurationEndsWithIncreasingSequences) {
  SyntheticSource source({16, 100.0f, 0.02f, wire::Encoding::F32});
  Broadcaster broadcaster(source.scene_info());
  auto sink = std::make_shared<CountingSink>();
  broadcaster.add_lossless(sink);
  FrameLoop loop(source, broadcaster, {Pacing::max, 0.5, false, false});
  std::promise<void> finished;
  loop.on_finished([&] { finished.set_value(); });
  loop.start();
  ASSERT_EQ(finished.get_future().wait_for(std::chrono::seconds(10)), std::future_status::ready);
  loop.stop();
  ASSERT_EQ(sink->sequences.size(), 50u);
  for (std::size_t i = 0; i < sink->sequences.size(); ++i) EXPECT_EQ(sink->sequences[i], i + 1);
  EXPECT_TRUE(loop.counters().finished);
  EXPECT_NEAR(loop.counters().sim_advanced, 0.5, 1e-9);
}

/// A source that fails on its fourth frame, as a --strict live source or a damaged replay does.
class FailingSource final : public FrameSource {
 public:
  FailingSource() : inner_({16, 100.0f, 0.02f, wire::Encoding::F32}) {}
  [[nodiscard]] SceneInfoData scene_info() const override { return inner_.scene_info(); }
  [[nodiscard]] EncodedFrame next_frame(const FrameRequest& request) override {
    if (request.sequence == 4) throw std::runtime_error("frame 4 went wrong");
    return inner_.next_frame(request);
  }
  [[nodiscard]] double sim_time() const override { return inner_.sim_time(); }
  void reset() override { inner_.reset(); }

 private:
  SyntheticSource inner_;
};

TEST(FrameLoop, AFailingSourceEndsTheLoopWithItsMessageAndNoHalfFrame) {
  FailingSource source;
  Broadcaster broadcaster(source.scene_info());
  auto sink = std::make_shared<CountingSink>();
  broadcaster.add_lossless(sink);
  FrameLoop loop(source, broadcaster, {Pacing::max, 0, false, false});
  EXPECT_EQ(loop.failure(), "");
  std::promise<void> finished;
  loop.on_finished([&] { finished.set_value(); });
  loop.start();
  ASSERT_EQ(finished.get_future().wait_for(std::chrono::seconds(10)), std::future_status::ready);
  loop.stop();
  EXPECT_EQ(loop.failure(), "frame 4 went wrong");
  EXPECT_TRUE(loop.counters().finished);
  // The frames before the failure went out, the failing one did not.
  EXPECT_EQ(sink->sequences, (std::vector<std::uint64_t>{1, 2, 3}));
}

TEST(FrameLoop, PauseStepResumeReset) {
  SyntheticSource source({16, 100.0f, 0.02f, wire::Encoding::F32});
  Broadcaster broadcaster(source.scene_info());
  auto sink = std::make_shared<CountingSink>();
  broadcaster.add_lossless(sink);
  FrameLoop loop(source, broadcaster, {Pacing::realtime, 0, false, true});
  loop.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(loop.counters().frames, 0u);  // started paused
  const auto step = apply(loop, wire::ControlAction::Step);
  EXPECT_TRUE(step.paused);
  EXPECT_DOUBLE_EQ(step.sim_time, 0.01);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(loop.counters().frames, 1u);  // exactly one frame per step
  const auto resumed = apply(loop, wire::ControlAction::Resume);
  EXPECT_FALSE(resumed.paused);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto paused = apply(loop, wire::ControlAction::Pause);
  EXPECT_TRUE(paused.paused);
  EXPECT_GT(paused.sim_time, 0.01);
  const auto frames_at_pause = loop.counters().frames;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(loop.counters().frames, frames_at_pause);
  const auto reset = apply(loop, wire::ControlAction::Reset);
  EXPECT_DOUBLE_EQ(reset.sim_time, 0.0);
  const auto seek = apply(loop, wire::ControlAction::Seek);
  EXPECT_TRUE(seek.accepted);
  loop.stop();
}

// --wait-for-clients: no step until enough clients subscribe; the first frame they get is the
// initial state, and the steps then follow from it. The recorder (lossless) does not count.
TEST(FrameLoop, WaitsForClientsBeforeTheFirstStep) {
  SyntheticSource source({16, 100.0f, 0.02f, wire::Encoding::F32});
  Broadcaster broadcaster(source.scene_info());
  auto recorder = std::make_shared<CountingSink>();
  broadcaster.add_lossless(recorder);
  FrameLoopOptions options;
  options.pacing = Pacing::max;
  options.duration = 0.1;
  options.wait_for_clients = 2;
  FrameLoop loop(source, broadcaster, options);
  std::promise<void> finished;
  loop.on_finished([&] { finished.set_value(); });
  loop.start();
  auto first = std::make_shared<CountingSink>();
  broadcaster.subscribe(first);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(loop.counters().frames, 0u) << "one client of two: still waiting";
  EXPECT_TRUE(recorder->sequences.empty()) << "the recorder got a step before the clients came";
  auto second = std::make_shared<CountingSink>();
  broadcaster.subscribe(second);
  ASSERT_EQ(finished.get_future().wait_for(std::chrono::seconds(10)), std::future_status::ready);
  loop.stop();
  EXPECT_EQ(loop.counters().frames, 10u);
  ASSERT_EQ(recorder->times.size(), 10u);
  EXPECT_DOUBLE_EQ(recorder->times.front(), 0.01) << "the first step is the first after t = 0";
}

}  // namespace
}  // namespace fluidcast::net
