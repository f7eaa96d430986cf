#pragma once
/// The live frame source: drives the SPH solver one output interval per frame and encodes the
/// particle positions once per frame (twice when some client asked for per-particle speed).

#include <memory>
#include <mutex>
#include <vector>

#include "net/frame_source.hpp"
#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::sources {

/// Options of the live source that are not part of the scene.
struct LiveSourceOptions {
  wire::Encoding encoding = wire::Encoding::F32;
  /// OpenMP threads for the solver (0 = default).
  int threads = 0;
};

/// A net::FrameSource backed by an sph::Solver.
class LiveSource final : public net::FrameSource {
 public:
  LiveSource(scene::Scene scene, LiveSourceOptions options);

  [[nodiscard]] SceneInfoData scene_info() const override { return info_; }
  [[nodiscard]] net::EncodedFrame next_frame(const net::FrameRequest& request) override;
  [[nodiscard]] double sim_time() const override { return solver_.time(); }
  void reset() override { solver_.reset(); }

  [[nodiscard]] const sph::Solver& solver() const { return solver_; }
  [[nodiscard]] std::optional<net::SolverCounters> solver_counters() const override;

 private:
  scene::Scene scene_;
  LiveSourceOptions options_;
  sph::Solver solver_;
  SceneInfoData info_;
  std::vector<float> speeds_;
  mutable std::mutex counters_mutex_;
  net::SolverCounters counters_;
};

}  // namespace fluidcast::sources
