// The synthetic source encodes the analytic positions; q16 decodes within half a step.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "net/synthetic_source.hpp"
#include "protocol/message_parser.hpp"

namespace fluidcast::net {
namespace {

const wire::Frame& frame_of(const SharedBuffer& buffer) {
  return *message_root(buffer->bytes())->payload_as_Frame();
}

TEST(SyntheticSource, F32FrameHoldsTheAnalyticPositionsAndSpeeds) {
  SyntheticSource source({500, 50.0f, 0.02f, wire::Encoding::F32});
  (void)source.next_frame({1, false});
  const auto f = source.next_frame({2, true});
  ASSERT_TRUE(f.plain && f.with_speed);
  EXPECT_EQ(f.sequence, 2u);
  EXPECT_DOUBLE_EQ(f.sim_time, 2.0 / 50.0);
  const auto& frame = frame_of(f.with_speed);
  std::vector<wire::Particle> particles;
  decode_particles(frame, particles);
  ASSERT_EQ(particles.size(), 500u);
  ASSERT_NE(frame.speed(), nullptr);
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Vec3f p = SyntheticSource::position(i, f.sim_time);
    EXPECT_EQ(particles[i].x(), p.x);
    EXPECT_EQ(particles[i].y(), p.y);
    EXPECT_EQ(particles[i].z(), p.z);
    EXPECT_EQ(particles[i].radius(), 0.02f);
    EXPECT_EQ(frame.speed()->Get(static_cast<flatbuffers::uoffset_t>(i)),
              SyntheticSource::speed(i, f.sim_time));
  }
  EXPECT_EQ(frame_of(f.plain).speed(), nullptr);
}

TEST(SyntheticSource, Q16PositionsWithinHalfAQuantisationStep) {
  SyntheticSource source({2000, 60.0f, 0.02f, wire::Encoding::Q16});
  const auto f = source.next_frame({1, false});
  const auto& frame = frame_of(f.plain);
  ASSERT_NE(frame.particles_q16(), nullptr);
  std::vector<wire::Particle> particles;
  decode_particles(frame, particles);
  ASSERT_EQ(particles.size(), 2000u);
  const double half_step = 0.5 / 65535.0 + 1e-7;  // unit box; plus float rounding
  double worst = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Vec3f p = SyntheticSource::position(i, f.sim_time);
    worst = std::max({worst, std::abs(double(particles[i].x()) - p.x),
                      std::abs(double(particles[i].y()) - p.y),
                      std::abs(double(particles[i].z()) - p.z)});
    EXPECT_NEAR(particles[i].radius(), 0.02f, 0.5 * 0.02 / 65535.0 + 1e-8);
  }
  EXPECT_LE(worst, half_step);
  EXPECT_GT(worst, 0.0);  // really quantised
  EXPECT_LT(f.plain->size(), 2000u * 16u);
}

TEST(SyntheticSource, ResetStartsOverAndSceneNamesParse) {
  SyntheticSource source({10, 10.0f, 0.02f, wire::Encoding::F32});
  (void)source.next_frame({1, false});
  (void)source.next_frame({2, false});
  EXPECT_DOUBLE_EQ(source.sim_time(), 0.2);
  source.reset();
  EXPECT_DOUBLE_EQ(source.sim_time(), 0.0);
  EXPECT_DOUBLE_EQ(source.next_frame({3, false}).sim_time, 0.1);
  EXPECT_EQ(SyntheticSource::parse_scene_name("synthetic:42"), 42u);
  EXPECT_EQ(SyntheticSource::parse_scene_name("dam_break.json"), 0u);
  EXPECT_THROW((void)SyntheticSource::parse_scene_name("synthetic:"), std::invalid_argument);
  EXPECT_THROW((void)SyntheticSource::parse_scene_name("synthetic:12x"), std::invalid_argument);
  EXPECT_THROW((void)SyntheticSource::parse_scene_name("synthetic:0"), std::invalid_argument);
}

}  // namespace
}  // namespace fluidcast::net
