#include "render/synthetic_frame_source.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "protocol/message_parser.hpp"

namespace fluidcast::render {

SyntheticFrameSource::SyntheticFrameSource(std::uint32_t ball_count, float ball_radius, wire::Encoding encoding)
    : ball_count_(ball_count) {
  if (ball_radius <= 0) {
    // N (4/3) pi a^3 = 0.1 (the unit box), but no bigger than 0.12.
    const double a = std::cbrt(0.1 / (static_cast<double>(std::max(1u, ball_count)) * 4.0 / 3.0 * std::numbers::pi));
    ball_radius = static_cast<float>(std::min(0.12, a));
  }
  ball_radius_ = ball_radius;
  scene_.scene_name = "synthetic";
  scene_.particle_count = ball_count;
  scene_.particle_radius = ball_radius;
  scene_.encoding = encoding;
  scene_.frame_rate = 30.0f;
}

FrameInput SyntheticFrameSource::frame_at(std::uint64_t sequence) const {
  const double t = static_cast<double>(sequence) / scene_.frame_rate;
  std::vector<wire::Particle> particles;
  particles.reserve(ball_count_);
  const float margin = 1.5f * ball_radius_;
  const float span = 1.0f - 2.0f * margin;
  for (std::uint32_t i = 0; i < ball_count_; ++i) {
    // Golden-ratio phases spread the balls; each coordinate follows its own slow sine.
    const double phase = 2.0 * std::numbers::pi * std::fmod(static_cast<double>(i) * 0.6180339887498949, 1.0);
    const double phase2 = 2.0 * std::numbers::pi * std::fmod(static_cast<double>(i) * 0.7548776662466927, 1.0);
    const double phase3 = 2.0 * std::numbers::pi * std::fmod(static_cast<double>(i) * 0.5698402909980532, 1.0);
    const auto coord = [&](double p, double w) {
      return margin + span * static_cast<float>(0.5 + 0.5 * std::sin(w * t + p));
    };
    particles.emplace_back(coord(phase, 0.9), coord(phase2, 0.7), coord(phase3, 1.1), ball_radius_);
  }
  FrameEncoding encoding;
  encoding.encoding = scene_.encoding;
  encoding.q16_box = scene_.domain;
  FrameInput input;
  input.scene = scene_;
  input.index = sequence;
  input.bytes = encode_frame(FrameHeader{sequence, t, 0}, particles, encoding);
  const VerifyResult verified = verify_message(input.bytes->bytes(), ParserLimits{kMaxServerMessageBytes, 64, 1u << 20});
  if (verified.status == ParseStatus::good) {
    input.frame = message_root(input.bytes->bytes())->payload_as_Frame();
  }
  return input;
}

std::optional<FrameInput> SyntheticFrameSource::poll() { return frame_at(next_sequence_++); }

}  // namespace fluidcast::render
