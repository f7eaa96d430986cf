// The adaptive thread count against frame times it is given: it finds the faster count within a
// trial, keeps a count that is only slightly faster, ignores an outlier frame, tries again after
// its period and follows a change of load, and never leaves 1..max.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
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
  o.window = 15;
  o.first_window = 5;
  o.warmup = 5;
  o.period = 50;
  o.margin = 0.05;
  return o;
}

TEST(ThreadTuner, StaysAtOneThreadWhenTwoAreSlower) {
  ThreadTuner tuner(2, small());
  EXPECT_EQ(tuner.threads(), 1) << "starts with one thread";
  // A busy machine: 2 threads 2.5 ms a step, 1 thread 1.9 ms.
  const auto cost = [](int n, int) { return n == 2 ? 2.5e-3 : 1.9e-3; };
  const auto used = feed(tuner, 15, cost);
  EXPECT_EQ(used[9], 1) << "a warm-up, then the first measured window";
  EXPECT_EQ(used[10], 2) << "the trial follows the first measured window";
  EXPECT_EQ(tuner.threads(), 1);
  EXPECT_EQ(tuner.switches(), 0u);
  EXPECT_EQ(tuner.last_comparison(), "2 threads 2.5 ms a step, 1 thread 1.9 ms a step");
  // The first decision is checked once, three windows on (a whole window: 2.5 is not 1.5x 1.9),
  // then the period (50 frames) doubles while trials lose.
  const auto after = feed(tuner, 90, cost);
  EXPECT_EQ(std::count(after.begin(), after.end(), 2), 15) << "one check window at 2 threads";
  EXPECT_EQ(tuner.chosen(), 1);
}

// Before a trial of more threads the solver checks for idle cores; without, the trial is skipped
// unmeasured and the count stays. A skip costs nothing, so before the first comparison the trial
// is offered again after a first window (a passing process should not cost a fresh server its
// first comparison), three times in a row, then a window on.
TEST(ThreadTuner, ATrialWithNoIdleCoreIsSkippedAndOfferedAgainSoon) {
  ThreadTuner tuner(2, small());  // first windows of 5 frames, windows of 15
  const auto cost = [](int n, int) { return n == 2 ? 36e-3 : 5e-3; };
  feed(tuner, 10, cost);  // warm-up and the first window at one thread
  ASSERT_EQ(tuner.threads(), 2) << "the trial follows the first window";
  EXPECT_TRUE(tuner.trial_up_pending());
  tuner.skip_trial();
  EXPECT_EQ(tuner.threads(), 1);
  EXPECT_FALSE(tuner.trial_up_pending());
  EXPECT_EQ(tuner.switches(), 0u);
  EXPECT_EQ(tuner.last_comparison(), "no idle core for 2 threads, 1 thread kept");
  // Skipped three times in a row, each offered again after a first window at one thread...
  for (int skip = 2; skip <= 3; ++skip) {
    const auto next = feed(tuner, 5, cost);
    EXPECT_EQ(std::count(next.begin(), next.end(), 2), 0);
    ASSERT_TRUE(tuner.trial_up_pending()) << "offered again, skip " << skip;
    tuner.skip_trial();
  }
  EXPECT_EQ(tuner.skipped(), 3u);
  // ...then only a window on.
  const auto after = feed(tuner, 5, cost);
  EXPECT_EQ(std::count(after.begin(), after.end(), 2), 0);
  EXPECT_FALSE(tuner.trial_up_pending()) << "not after a first window any more";
  feed(tuner, 10, cost);
  EXPECT_TRUE(tuner.trial_up_pending()) << "a window (15 frames) after the third skip";
  tuner.skip_trial();
  tuner.skip_trial();  // nothing to skip: no trial pending
  EXPECT_EQ(tuner.skipped(), 4u);
  // When a trial does run and loses, the first comparison is made (the next skip waits a window).
  feed(tuner, 15, cost);
  ASSERT_TRUE(tuner.trial_up_pending());
  feed(tuner, 1, cost);  // the trial's first frame at 7x: given up
  EXPECT_EQ(tuner.threads(), 1);
  EXPECT_EQ(tuner.last_comparison(), "2 threads 36 ms a step, 1 thread 5 ms a step");
}

TEST(ThreadTuner, AHopelessTrialIsCutShortAfterOneFrame) {
  ThreadTuner tuner(2, small());
  // Heavily loaded: 2 threads 36 ms a step, 1 thread 5 ms (measured on a busy 2-core machine).
  const auto cost = [](int n, int) { return n == 2 ? 36e-3 : 5e-3; };
  const auto first = feed(tuner, 15, cost);
  EXPECT_EQ(std::count(first.begin(), first.end(), 2), 1);
  EXPECT_EQ(tuner.chosen(), 1);
  const auto after = feed(tuner, 75, cost);
  EXPECT_EQ(std::count(after.begin(), after.end(), 2), 1) << "the check, given up after one frame";
  EXPECT_EQ(tuner.chosen(), 1);
}

TEST(ThreadTuner, ClimbsToAllCoresWhenTheyAreFasterButNotForNoise) {
  ThreadTuner tuner(2, small());
  feed(tuner, 15, [](int n, int) { return n == 2 ? 1.0e-3 : 1.5e-3; });  // quiet: 2 threads win
  EXPECT_EQ(tuner.threads(), 2);
  EXPECT_EQ(tuner.switches(), 1u);
  ThreadTuner close(2, small());
  feed(close, 15, [](int n, int) { return n == 2 ? 0.98e-3 : 1.00e-3; });  // 2 % faster: within the margin
  EXPECT_EQ(close.threads(), 1) << "a 2 % gain is noise, not a reason to switch";
}

TEST(ThreadTuner, TheWarmUpDoesNotDecide) {
  ThreadTuner tuner(2, small());
  // A fresh process: its first frames are slow (threads start, memory is first touched); then,
  // busy, 1 thread is the faster. Measured from the first frame, 1 thread would look slower.
  feed(tuner, 15, [](int n, int k) { return k < 5 ? 9e-3 : (n == 1 ? 1.5e-3 : 2.0e-3); });
  EXPECT_EQ(tuner.chosen(), 1);
  EXPECT_EQ(tuner.switches(), 0u);
}

TEST(ThreadTuner, StallsCountAgainstACount) {
  ThreadTuner tuner(2, small());
  // A busy machine: most 2-thread frames are fast, but one in five stalls (a thread lost its
  // core and the barriers wait for it), which makes 2 threads the slower on the whole.
  feed(tuner, 15, [](int n, int k) { return n == 2 ? (k % 5 == 2 ? 20e-3 : 1.0e-3) : 2.5e-3; });
  EXPECT_EQ(tuner.chosen(), 1) << "the window's mean, stalls included (a median would pick 2)";
}

TEST(ThreadTuner, TriesAgainAndFollowsTheLoad) {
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
  run(185);
  EXPECT_EQ(tuner.chosen(), 2) << "quiet now: the check found 2 threads faster";
  EXPECT_EQ(tuner.switches(), 1u);
}

TEST(ThreadTuner, StaysWithinOneToMaxAndClimbsBothWays) {
  ThreadTuner one(1, small());
  EXPECT_FALSE(one.record(1.0, 4));
  EXPECT_EQ(one.threads(), 1);
  ThreadTuner four(4, small());
  // More is always faster: 1 -> 2 -> 4, each switch followed by a trial further up.
  const auto used = feed(four, 200, [](int n, int) { return 1e-3 / n; });
  for (const int n : used) {
    EXPECT_GE(n, 1);
    EXPECT_LE(n, 4);
  }
  EXPECT_EQ(four.chosen(), 4);
  EXPECT_EQ(four.switches(), 2u);
  // Then 2 becomes the best (a load that leaves two cores): 4 steps down to it at a trial.
  feed(four, 800, [](int n, int) { return n == 2 ? 1e-3 : 3e-3; });
  EXPECT_EQ(four.chosen(), 2);
  EXPECT_FALSE(four.record(1.0, 0)) << "a frame without substeps (paused) measures nothing";
}

// The solver with kAdaptiveThreads gives the same particles as with a fixed count: the sums are
// in a fixed order, so switching counts changes nothing but the time.
TEST(ThreadTuner, AdaptiveSolverMatchesAFixedCountBitForBit) {
  // The defaults: a 5-frame warm-up and first windows of 5, so 60 frames see the first trial.
  const auto scene = scene::load_scene("dam_break");
  Solver adaptive(scene, Solver::kAdaptiveThreads), fixed(scene, 1);
  ASSERT_NE(adaptive.thread_tuner(), nullptr);
  EXPECT_EQ(fixed.thread_tuner(), nullptr);
  std::set<int> counts;
  for (int frame = 0; frame < 60; ++frame) {
    counts.insert(adaptive.threads_in_use());
    adaptive.advance_frame();
    fixed.advance_frame();
  }
  // Its first trial (from frame 10, after a warm-up and a first measured window) ran at another
  // count, unless every trial found no idle core (a loaded machine: the test suite runs two at
  // once), when it is skipped unmeasured and the count never changes.
  if (adaptive.thread_tuner()->max_threads() > 1 && adaptive.thread_tuner()->skipped() == 0) {
    EXPECT_GE(counts.size(), 2u);
  } else if (counts.size() < 2) {
    std::printf("no trial ran (%llu skipped for want of an idle core): bit-identity checked at one count\n",
                static_cast<unsigned long long>(adaptive.thread_tuner()->skipped()));
  }
  ASSERT_EQ(adaptive.size(), fixed.size());
  for (std::size_t i = 0; i < adaptive.size(); ++i) {
    ASSERT_EQ(adaptive.x()[i], fixed.x()[i]) << i;
    ASSERT_EQ(adaptive.y()[i], fixed.y()[i]) << i;
  }
}

}  // namespace
}  // namespace fluidcast::sph
