#pragma once
/// `--renderer auto`: which of two renderers draws the next frame, from what each frame has cost
/// on this device, for this scene and view. It tries each once, then takes the cheaper by a
/// moving average of its recent frames, and every `probe_interval` frames gives the other one a
/// frame to see whether the scene or the view has changed the answer. No GL: tests drive it.

#include <array>
#include <cstdint>

namespace fluidcast::render {

class RendererChooser {
 public:
  explicit RendererChooser(int probe_interval = 60, double smoothing = 0.3)
      : probe_interval_(probe_interval), smoothing_(smoothing) {}

  /// The renderer (0 or 1) for the next frame.
  [[nodiscard]] int next() const {
    for (int r = 0; r < 2; ++r)
      if (samples_[static_cast<std::size_t>(r)] == 0) return r;  // not measured yet
    const int best = cost_[0] <= cost_[1] ? 0 : 1;
    return frames_since_probe_ + 1 >= probe_interval_ ? 1 - best : best;
  }
  /// What a frame drawn by `renderer` cost (milliseconds of wall time, update and draw).
  void record(int renderer, double ms) {
    const auto r = static_cast<std::size_t>(renderer);
    const int best_before = cost_[0] <= cost_[1] ? 0 : 1;
    const bool probing = samples_[0] > 0 && samples_[1] > 0 && renderer != best_before;
    cost_[r] = samples_[r] == 0 ? ms : (1 - smoothing_) * cost_[r] + smoothing_ * ms;
    ++samples_[r];
    frames_since_probe_ = probing ? 0 : frames_since_probe_ + 1;
  }
  [[nodiscard]] double cost(int renderer) const { return cost_[static_cast<std::size_t>(renderer)]; }
  [[nodiscard]] std::uint64_t samples(int renderer) const { return samples_[static_cast<std::size_t>(renderer)]; }
  /// Forgets the measurements (a new scene).
  void reset() {
    cost_ = {0, 0};
    samples_ = {0, 0};
    frames_since_probe_ = 0;
  }

 private:
  int probe_interval_;
  double smoothing_;
  std::array<double, 2> cost_{0, 0};
  std::array<std::uint64_t, 2> samples_{0, 0};
  int frames_since_probe_ = 0;
};

}  // namespace fluidcast::render
