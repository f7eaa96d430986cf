#include "sph/thread_tuner.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

namespace fluidcast::sph {

ThreadTuner::ThreadTuner(int max_threads) : ThreadTuner(max_threads, Options{}) {}

ThreadTuner::ThreadTuner(int max_threads, Options options)
    : max_(std::max(1, max_threads)), options_(options), current_(1), chosen_(1) {
  options_.window = std::max(1, options_.window);
  options_.first_window = std::clamp(options_.first_window, 1, options_.window);
  options_.warmup = std::max(0, options_.warmup);
  options_.period = std::max(options_.window, options_.period);
  next_trial_ = options_.period;
}

int ThreadTuner::neighbour(int count) {
  // Between 1 and max the trials alternate down and up, so that a count that lost under load
  // is tried again once the load is gone.
  const bool up = count == 1 || (count < max_ && (up_next_ = !up_next_));
  return up ? std::min(max_, 2 * count) : std::max(1, count / 2);
}


void ThreadTuner::skip_trial() {
  if (current_ == chosen_) return;
  const int tried = current_;
  current_ = chosen_;
  // Nothing was spent: asked again soon (the load may have been a passing process): before the
  // first comparison after a first window, three times, then a window on; no back-off.
  frames_since_trial_ = 0;
  ++skipped_;
  skipped_in_a_row_ = std::min(skipped_in_a_row_ + 1, kFirstSkips);
  next_trial_ = !compared_ && skipped_in_a_row_ < kFirstSkips ? options_.first_window : options_.window;
  comparison_ = "no idle core for " + std::to_string(tried) + " threads, " + std::to_string(chosen_) +
                (chosen_ == 1 ? " thread" : " threads") + " kept";
}

bool ThreadTuner::record(double wall_seconds, int substeps) {
  if (max_ == 1 || substeps <= 0 || !(wall_seconds >= 0)) return false;
  // The first frames warm up (threads started, memory first touched) and are not compared.
  if (warm_frames_ < options_.warmup) {
    ++warm_frames_;
    return false;
  }
  window_seconds_ += wall_seconds;
  window_substeps_ += substeps;
  ++window_frames_;
  ++frames_since_trial_;
  const bool trial = current_ != chosen_;
  const bool first = !compared_;
  // The window's wall time over its substeps: the stalls of a thread that lost its core are the
  // cost of a busy machine, so they count (a median hid them: 2 threads read 3.1 ms a step
  // against 1 thread's 5.5 while running 3x slower overall).
  const double measured = window_seconds_ / static_cast<double>(window_substeps_);
  // A trial that is already far behind after one frame is given up: on a busy machine a window
  // at the wrong count costs seconds (2 threads ran 36 ms a step against 1 thread's 5, and once
  // 338 ms).
  const bool hopeless = trial && measured > kGiveUp * chosen_mean_;
  if (window_frames_ < (first ? options_.first_window : options_.window) && !hopeless) return false;
  window_seconds_ = 0;
  window_substeps_ = 0;
  window_frames_ = 0;
  if (!trial) {
    // The chosen count's window: remember it, and start a trial when one is due (the first
    // right after the first window: a busy machine is found within seconds).
    chosen_mean_ = measured;
    if ((first && skipped_in_a_row_ < kFirstSkips) || frames_since_trial_ >= next_trial_) current_ = neighbour(chosen_);
    return false;
  }
  // The trial's window against the chosen count's last one.
  frames_since_trial_ = 0;
  compared_ = true;
  skipped_in_a_row_ = 0;
  const int tried = current_;
  const auto label = [](int n, double seconds) {
    char text[64];
    std::snprintf(text, sizeof text, "%d thread%s %.3g ms a step", n, n == 1 ? "" : "s", 1e3 * seconds);
    return std::string(text);
  };
  comparison_ = label(tried, measured) + ", " + label(chosen_, chosen_mean_);
  if (measured < chosen_mean_ * (1.0 - options_.margin)) {
    // After a switch the next trial comes soon (three windows on) and goes up: further up while
    // more cores keep paying, back down from all cores as a check.
    chosen_ = tried;
    chosen_mean_ = measured;
    ++switches_;
    lost_trials_ = 0;
    next_trial_ = 3 * options_.window;
    up_next_ = false;  // neighbour() flips it to up
    return true;
  }
  current_ = chosen_;
  if (first) {
    // The first comparison's windows are short and a fresh process's first frames at more
    // threads run slower than later ones: it is checked again soon, and is not a lost trial.
    next_trial_ = 3 * options_.window;
  } else {
    // Trials that keep losing come less often (up to 8 periods apart); a switch resets that.
    lost_trials_ = std::min(lost_trials_ + 1, 3);
    next_trial_ = options_.period << lost_trials_;
  }
  return false;
}

}  // namespace fluidcast::sph
