#pragma once
/// The solver's adaptive thread count (#31: two threads ran up to 30x slower than one on a busy
/// machine, and the server's default was all cores). The DFSPH step runs thousands of parallel
/// regions per simulated second, each ending in a barrier that waits for the slowest thread, so a
/// thread that loses its core stalls them all; how many threads pay depends on the machine's load
/// right now, which only a measurement tells.
///
/// The tuner measures the wall time per substep (the work of a substep changes slowly) and
/// compares thread counts by its mean over a window of frames, stalls included. It starts at one
/// thread (on a busy machine a single frame at two can take a second, so it risks one frame
/// there rather than a window), runs a window at its count, then a trial window at a neighbouring
/// count (twice it, or half: from 1 up, from all cores down, in between alternately), and keeps
/// whichever was faster by more than `margin`. After a switch, and after the first comparison,
/// the next trial comes three windows on (a switch goes on climbing while more cores pay, a
/// decision made on short or noisy windows is checked); then every `period` frames (10 s), up to
/// eight periods apart while trials keep losing. A trial whose first frame is 1.5x slower is given up at
/// once. The first frames are a warm-up, and the first comparison's windows are short. Results do not depend on the count (the solver's sums are in a
/// fixed order), so switching is free of side effects. Pure: it only sees the times it is given.

#include <cstdint>
#include <string>

namespace fluidcast::sph {

class ThreadTuner {
 public:
  struct Options {
    /// Frames per measurement window (half a second at 60 frames/s).
    int window = 30;
    /// Frames per window of the first comparison: a fresh server on a busy machine must not
    /// spend seconds at the wrong count before it first compares.
    int first_window = 5;
    /// Frames at the start that are not measured (threads start, memory is first touched).
    int warmup = 5;
    /// Frames between trials of the other count (10 s at 60 frames/s), doubling up to 8x while
    /// trials lose: on a busy machine one frame at the wrong count can take a second, and a load
    /// that comes later (a viewer started beside the server) must be found within seconds.
    int period = 600;
    /// A trial count is kept when its mean step is faster by more than this fraction.
    double margin = 0.05;
  };

  /// Counts from 1 to `max_threads` (at least 1); starts at 1.
  explicit ThreadTuner(int max_threads);
  ThreadTuner(int max_threads, Options options);

  /// The count the next frame runs with.
  [[nodiscard]] int threads() const { return current_; }
  [[nodiscard]] int max_threads() const { return max_; }
  /// After each frame: its wall seconds and substeps, run at threads(). Returns true when a
  /// finished comparison changed the chosen count (a trial that lost, and the count restored,
  /// returns false).
  bool record(double wall_seconds, int substeps);
  /// Ends a trial that has not run yet as lost, without measuring it: the solver calls it before a
  /// trial of more threads when the machine has no idle core for them (every barrier of a step
  /// would then wait a scheduler slice for a thread that lost its core: one substep at two threads
  /// beside two busy processes took 371-382 ms against 5-7 ms at one). Costing nothing, it is
  /// asked again soon: before the first comparison after a first window (three times in a row),
  /// otherwise a window on.
  void skip_trial();
  /// Trials skipped so.
  [[nodiscard]] std::uint64_t skipped() const { return skipped_; }
  /// Whether the count threads() runs next is a trial of more threads than the chosen count.
  [[nodiscard]] bool trial_up_pending() const { return current_ > chosen_ && window_frames_ == 0; }
  /// The count chosen by the last comparison (threads() may be a trial just now).
  [[nodiscard]] int chosen() const { return chosen_; }
  /// The last comparison, for the stats line: "1 thread 1.21 ms a step, 2 threads 3.40 ms".
  [[nodiscard]] const std::string& last_comparison() const { return comparison_; }
  /// Comparisons that changed the chosen count.
  [[nodiscard]] std::uint64_t switches() const { return switches_; }

 private:
  [[nodiscard]] int neighbour(int count);

  int max_;
  Options options_;
  int current_, chosen_;
  /// A trial runs while current_ != chosen_.
  bool up_next_ = false;
  int warm_frames_ = 0;
  int next_trial_ = 0;
  int lost_trials_ = 0;
  /// A trial whose mean step passes this multiple of the chosen count's is given up.
  static constexpr double kGiveUp = 1.5;
  int frames_since_trial_ = 0;
  /// The chosen count's mean wall time per substep over its last window.
  double chosen_mean_ = 0;
  double window_seconds_ = 0;
  std::int64_t window_substeps_ = 0;
  int window_frames_ = 0;
  std::string comparison_;
  std::uint64_t switches_ = 0;
  std::uint64_t skipped_ = 0;
  /// Skips in a row before the first comparison that are offered again after a first window.
  static constexpr int kFirstSkips = 3;
  int skipped_in_a_row_ = 0;
  /// Whether a trial has been measured and compared (the first comparison's windows are short).
  bool compared_ = false;
};

}  // namespace fluidcast::sph
