// The adaptive thread count against frame times it is given: it finds the faster count within a
// trial, keeps a count that is only slightly faster, ignores an outlier frame, tries again after
// its period and follows a change of load, and never leaves 1..max.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "scene/scene.hpp"
#include "sph/solver.hpp"
#include "sph/thread_tuner.hpp"

namespace fluidcast::sph {
namespace {

/// Feeds `frames` frames whose per-substep time at n threads is cost(n); returns the counts used.
template <class Cost>
std::vector<int> feed(ThreadTuner& tuner, int frames, Cost&& cost) {
  std::vector<int> used;
  for (int k = 0; k < frames; ++k) {
    used.push_back(tuner.threads());
    tuner.record(cost(tuner.threads(), k) * 4, 4);  // 4 substeps a frame
  }
  return used;
}

ThreadTuner::Options small() {
  ThreadTuner::Options o;
  o.window = 15;  // the first comparison's windows: 5 frames
  o.warmup = 5;
  o.period = 50;
  o.margin = 0.05;
  return o;
}

TEST(ThreadTuner, DropsToOneThreadWhenTwoAreSlower) {
  ThreadTuner tuner(2, small());
  EXPECT_EQ(tuner.threads(), 2) << "starts with all cores";
  // A busy machine: 2 threads 2.5 ms a step, 1 thread 1.9 ms (a narrow win: checked soon).
  const auto used = feed(tuner, 15, [](int n, int) { return n == 2 ? 2.5e-3 : 1.9e-3; });
  EXPECT_EQ(used[0], 2);
  EXPECT_EQ(used[9], 2) << "a warm-up window, then the first measured one";
  EXPECT_EQ(used[10], 1) << "the trial window follows the first measured one";
  EXPECT_EQ(tuner.threads(), 1);
  EXPECT_EQ(tuner.chosen(), 1);
  EXPECT_EQ(tuner.switches(), 1u);
  EXPECT_EQ(tuner.last_comparison(), "1 thread 1.9 ms a step, 2 threads 2.5 ms a step");
  // It checks the switch once, three windows on, and stays (the period is 50 frames).
  const auto after = feed(tuner, 75, [](int n, int) { return n == 2 ? 2.5e-3 : 1.9e-3; });
  EXPECT_EQ(std::count(after.begin(), after.end(), 2), 15) << "one check window at 2 threads";
  EXPECT_EQ(after.front(), 1);
  EXPECT_EQ(after.back(), 1);
  EXPECT_EQ(tuner.chosen(), 1);
  EXPECT_EQ(tuner.switches(), 1u);
}

TEST(ThreadTuner, AClearWinIsNotCheckedAndAHopelessTrialIsCutShort) {
  ThreadTuner tuner(2, small());
  // Heavily loaded: 2 threads 36 ms a step, 1 thread 5 ms (measured on a busy 2-core machine).
  const auto cost = [](int n, int) { return n == 2 ? 36e-3 : 5e-3; };
  feed(tuner, 15, cost);
  ASSERT_EQ(tuner.chosen(), 1);
  // No check three windows on; the periodic trial (50 frames on) is given up after one frame.
  const auto after = feed(tuner, 75, cost);
  EXPECT_EQ(std::count(after.begin(), after.end(), 2), 1);
  EXPECT_EQ(tuner.chosen(), 1);
}

TEST(ThreadTuner, KeepsAllCoresWhenTheyAreFasterOrBarelySlower) {
  ThreadTuner tuner(2, small());
  feed(tuner, 15, [](int n, int) { return n == 2 ? 1.0e-3 : 1.5e-3; });  // quiet: 2 threads win
  EXPECT_EQ(tuner.threads(), 2);
  EXPECT_EQ(tuner.switches(), 0u);
  ThreadTuner close(2, small());
  feed(close, 15, [](int n, int) { return n == 2 ? 1.00e-3 : 0.98e-3; });  // 2 % faster: within the margin
  EXPECT_EQ(close.threads(), 2) << "a 2 % gain is noise, not a reason to switch";
}

TEST(ThreadTuner, TheWarmUpWindowDoesNotDecide) {
  ThreadTuner tuner(2, small());
  // A fresh process: the first frames at 2 threads are slow (threads started, memory first
  // touched), then 2 threads are the faster.
  feed(tuner, 15, [](int n, int k) { return k < 5 ? 9e-3 : (n == 2 ? 1.0e-3 : 1.5e-3); });
  EXPECT_EQ(tuner.chosen(), 2);
  EXPECT_EQ(tuner.switches(), 0u);
}

TEST(ThreadTuner, StallsCountAgainstACount) {
  ThreadTuner tuner(2, small());
  // A busy machine: most 2-thread frames are fast, but one in five stalls (a thread lost its
  // core and the barriers wait for it), which makes 2 threads the slower on the whole.
  feed(tuner, 15, [](int n, int k) { return n == 2 ? (k % 5 == 2 ? 20e-3 : 1.0e-3) : 2.5e-3; });
  EXPECT_EQ(tuner.chosen(), 1) << "the window's mean, stalls included (a median would pick 2)";
}

TEST(ThreadTuner, TriesAgainAfterItsPeriodAndFollowsTheLoad) {
  ThreadTuner tuner(2, small());
  // Busy for the first 60 frames (1 thread wins), then quiet (2 threads win).
  const auto cost = [](int n, int k) { return k < 60 ? (n == 2 ? 3e-3 : 2e-3) : (n == 2 ? 1e-3 : 2e-3); };
  int k0 = 0;
  const auto run = [&](int frames) {
    auto used = feed(tuner, frames, [&](int n, int k) { return cost(n, k0 + k); });
    k0 += frames;
    return used;
  };
  run(15);
  ASSERT_EQ(tuner.chosen(), 1);
  run(185);  // past the load change and the next trial (two periods on: the check trial lost)
  EXPECT_EQ(tuner.chosen(), 2) << "quiet again: back to all cores at the next trial";
  EXPECT_EQ(tuner.switches(), 2u);
}

TEST(ThreadTuner, StaysWithinOneToMaxAndIgnoresEmptyFrames) {
  ThreadTuner one(1, small());
  EXPECT_FALSE(one.record(1.0, 4));
  EXPECT_EQ(one.threads(), 1);
  ThreadTuner four(4, small());
  const auto used = feed(four, 300, [](int n, int) { return 1e-3 * n; });  // fewer is always faster
  for (const int n : used) {
    EXPECT_GE(n, 1);
    EXPECT_LE(n, 4);
  }
  EXPECT_EQ(four.chosen(), 1) << "halving twice: 4 -> 2 -> 1";
  // From 2 of 4 the trials go both ways: when 4 become the fastest, 2 climbs back to them.
  ThreadTuner back(4, small());
  feed(back, 60, [](int n, int) { return n == 2 ? 1e-3 : 3e-3; });  // 2 is best
  ASSERT_EQ(back.chosen(), 2);
  feed(back, 800, [](int n, int) { return n == 4 ? 0.5e-3 : n == 2 ? 1e-3 : 3e-3; });
  EXPECT_EQ(back.chosen(), 4);
  EXPECT_FALSE(four.record(1.0, 0)) << "a frame without substeps (paused) measures nothing";
}

// The solver with kAdaptiveThreads gives the same particles as with a fixed count: the sums are
// in a fixed order, so switching counts changes nothing but the time.
TEST(ThreadTuner, AdaptiveSolverMatchesAFixedCountBitForBit) {
  const auto scene = scene::load_scene("dam_break");
  Solver adaptive(scene, Solver::kAdaptiveThreads), fixed(scene, 1);
  ASSERT_NE(adaptive.thread_tuner(), nullptr);
  EXPECT_EQ(fixed.thread_tuner(), nullptr);
  std::set<int> counts;
  for (int frame = 0; frame < 90; ++frame) {
    counts.insert(adaptive.threads_in_use());
    adaptive.advance_frame();
    fixed.advance_frame();
  }
  // Its first trial (frames 20-29, after a warm-up and a first measured window) ran at another count.
  if (adaptive.thread_tuner()->max_threads() > 1) {
    EXPECT_GE(counts.size(), 2u);
  }
  ASSERT_EQ(adaptive.size(), fixed.size());
  for (std::size_t i = 0; i < adaptive.size(); ++i) {
    ASSERT_EQ(adaptive.x()[i], fixed.x()[i]) << i;
    ASSERT_EQ(adaptive.y()[i], fixed.y()[i]) << i;
  }
}

}  // namespace
}  // namespace fluidcast::sph
