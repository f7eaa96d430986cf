#pragma once
/// A frame source without a server: N balls moving on analytic (Lissajous) paths in the unit
/// box, encoded as real Frame messages (F32 or Q16) and verified like received ones. For tests,
/// benchmarks and demos.

#include <cstdint>

#include "render/frame_source.hpp"

namespace fluidcast::render {

/// Synthetic frames; a new one at every poll(), time advancing by 1 / frame_rate.
class SyntheticFrameSource final : public FrameSource {
 public:
  /// `ball_radius` <= 0 picks a radius that keeps the fluid volume fraction about 10 %.
  SyntheticFrameSource(std::uint32_t ball_count, float ball_radius = 0, wire::Encoding encoding = wire::Encoding::F32);
  [[nodiscard]] std::optional<FrameInput> poll() override;
  [[nodiscard]] bool alive() const override { return true; }
  [[nodiscard]] std::string status() const override { return "synthetic"; }
  /// The frame at `sequence` (time sequence / frame_rate), deterministic.
  [[nodiscard]] FrameInput frame_at(std::uint64_t sequence) const;
  [[nodiscard]] const SceneInfoData& scene() const { return scene_; }

 private:
  SceneInfoData scene_;
  std::uint32_t ball_count_;
  float ball_radius_;
  std::uint64_t next_sequence_ = 0;
};

}  // namespace fluidcast::render
