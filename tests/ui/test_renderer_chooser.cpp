// --renderer auto's choice from measured frame costs: each renderer tried once, then the cheaper,
// the other retried every probe interval, and a change of costs (the view, the scene) followed.
#include <gtest/gtest.h>

#include "render/renderer_chooser.hpp"

namespace fluidcast::render {
namespace {

// Runs `frames` frames with fixed costs per renderer; returns how many each drew.
std::array<int, 2> run(RendererChooser& chooser, int frames, double cost0, double cost1) {
  std::array<int, 2> drawn{0, 0};
  for (int f = 0; f < frames; ++f) {
    const int r = chooser.next();
    ++drawn[static_cast<std::size_t>(r)];
    chooser.record(r, r == 0 ? cost0 : cost1);
  }
  return drawn;
}

TEST(RendererChooser, TriesEachOnceThenKeepsTheCheaperAndProbesTheOther) {
  RendererChooser chooser(/*probe_interval=*/10);
  EXPECT_EQ(chooser.next(), 0);
  chooser.record(0, 30.0);
  EXPECT_EQ(chooser.next(), 1);
  chooser.record(1, 10.0);
  const auto drawn = run(chooser, 100, 30.0, 10.0);
  // The cheaper one draws all but the probes: one frame in ten.
  EXPECT_EQ(drawn[0], 10);
  EXPECT_EQ(drawn[1], 90);
  EXPECT_DOUBLE_EQ(chooser.cost(0), 30.0);
}

TEST(RendererChooser, FollowsAChangeOfCosts) {
  RendererChooser chooser(10);
  const auto before = run(chooser, 50, 10.0, 30.0);  // metaballs cheaper
  EXPECT_GT(before[0], before[1]);
  // The view changes: metaballs now cost 60 ms, screen-space still 30. The next probe of
  // screen-space sees it, and within a few frames metaballs only get the probes.
  (void)run(chooser, 30, 60.0, 30.0);
  const auto drawn = run(chooser, 100, 60.0, 30.0);
  EXPECT_EQ(drawn[0], 10);
  EXPECT_EQ(drawn[1], 90);
}

TEST(RendererChooser, ResetForgetsTheMeasurements) {
  RendererChooser chooser(10);
  (void)run(chooser, 20, 10.0, 30.0);
  chooser.reset();
  EXPECT_EQ(chooser.samples(0), 0u);
  EXPECT_EQ(chooser.next(), 0);
  chooser.record(0, 50.0);
  EXPECT_EQ(chooser.next(), 1) << "a new scene: both are tried again";
}

}  // namespace
}  // namespace fluidcast::render
