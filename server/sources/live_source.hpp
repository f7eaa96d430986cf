#pragma once
/// The live frame source: drives the SPH solver one output interval per frame and encodes the
/// particle positions once per frame (twice when some client asked for per-particle speed).

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "net/frame_source.hpp"
#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sources {

/// Options of the live source that are not part of the scene.
struct LiveSourceOptions {
  wire::Encoding encoding = wire::Encoding::F32;
  /// Solver threads: sph::Solver::kAdaptiveThreads adapts (the server's default), 0 is the
  /// OpenMP default, N exactly N.
  int threads = 0;
  /// Stop at the first frame with a stability event (a repair or an unconverged solve):
  /// next_frame throws std::runtime_error naming the frame and the events.
  bool strict = false;
};

/// "3 speeds cut to the limit, 1 NaN particle repaired" for a frame's events ("" when none).
[[nodiscard]] std::string describe_events(const sph::Solver::FrameStats& stats);

/// A net::FrameSource backed by an sph::Solver.
class LiveSource final : public net::FrameSource {
 public:
  LiveSource(scene::Scene scene, LiveSourceOptions options);

  [[nodiscard]] SceneInfoData scene_info() const override { return info_; }
  [[nodiscard]] net::EncodedFrame next_frame(const net::FrameRequest& request) override;
  /// The solver's current state, before any step (nothing once a frame was stepped).
  [[nodiscard]] std::optional<net::EncodedFrame> initial_frame(const net::FrameRequest& request) override;
  [[nodiscard]] double sim_time() const override { return solver_.time(); }
  void reset() override { solver_.reset(); }

  [[nodiscard]] const sph::Solver& solver() const { return solver_; }
  [[nodiscard]] std::optional<net::SolverCounters> solver_counters() const override;

 private:
  // The solver's current state as a frame, marked with `repairs`.
  net::EncodedFrame encode(const net::FrameRequest& request, const wire::FrameRepairs& repairs);

  scene::Scene scene_;
  LiveSourceOptions options_;
  sph::Solver solver_;
  SceneInfoData info_;
  std::vector<float> speeds_;
  mutable std::mutex counters_mutex_;
  net::SolverCounters counters_;
};

}  // namespace fluidcast::sources
