#pragma once
/// A test and diagnostic frame source (`--scene synthetic:N`): N particles on analytic
/// Lissajous paths inside the unit box. No physics; its positions are a pure function of the
/// particle index and the simulated time, so tests can check every byte that arrives.

#include <cstddef>
#include <string>
#include <vector>

#include "net/frame_source.hpp"

namespace fluidcast::net {

/// Settings of the synthetic source.
struct SyntheticOptions {
  std::size_t particle_count = 1000;
  float frame_rate = 60.0f;
  float particle_radius = 0.02f;
  wire::Encoding encoding = wire::Encoding::F32;
};

/// N particles on analytic paths: a frame source for tests, benchmarks and demos.
class SyntheticSource final : public FrameSource {
 public:
  explicit SyntheticSource(SyntheticOptions options);

  [[nodiscard]] SceneInfoData scene_info() const override;
  [[nodiscard]] EncodedFrame next_frame(const FrameRequest& request) override;
  [[nodiscard]] double sim_time() const override { return sim_time_; }
  void reset() override;
  bool seek(double sim_time) override;

  /// Position of particle `index` at simulated time `t` (what next_frame() encodes).
  [[nodiscard]] static Vec3f position(std::size_t index, double t);
  /// Speed of particle `index` at time `t`, m/s.
  [[nodiscard]] static float speed(std::size_t index, double t);

  /// Parses "synthetic:N" (N >= 1); returns 0 when `scene` is not a synthetic scene name.
  /// Throws std::invalid_argument naming the text when N is not a positive integer.
  [[nodiscard]] static std::size_t parse_scene_name(const std::string& scene);

 private:
  /// Angular frequencies and phases of one particle's path.
  struct Path {
    double wx, wy, wz, px, py, pz;
  };
  [[nodiscard]] static Path path_of(std::size_t index);
  [[nodiscard]] static Vec3f position_on(const Path& path, double t);
  void fill(double t);

  SyntheticOptions options_;
  std::uint64_t frames_since_reset_ = 0;
  double sim_time_ = 0;
  std::vector<Path> paths_;
  std::vector<float> x_, y_, z_, speed_;
};

}  // namespace fluidcast::net
