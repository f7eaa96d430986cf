// Round trip of every message type through the encoder, the parser and the decoders.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "protocol/message_parser.hpp"
#include "protocol/messages.hpp"

namespace fluidcast {
namespace {

// Keeps every parsed buffer alive for the whole test program, so the returned tables stay valid.
std::vector<SharedBuffer>& kept() {
  static std::vector<SharedBuffer> buffers;
  return buffers;
}

const wire::Message* parse_one(const SharedBuffer& buffer) {
  kept().push_back(buffer);
  const VerifyResult r = verify_message(buffer->bytes(), ParserLimits{64u << 20, 16, 1024});
  EXPECT_EQ(r.status, ParseStatus::good) << r.error;
  EXPECT_EQ(r.message_bytes, buffer->size());
  return message_root(buffer->bytes());
}

TEST(Messages, HelloRoundTrip) {
  HelloData hello{kProtocolVersion, "viewer-7", false, static_cast<std::uint32_t>(wire::Extras::Speed), "s3cret"};
  const auto* m = parse_one(encode_hello(hello));
  ASSERT_EQ(m->payload_type(), wire::Payload::Hello);
  EXPECT_EQ(to_hello_data(*m->payload_as_Hello()), hello);
}

TEST(Messages, HelloWithoutTokenHasNoTokenField) {
  const auto* m = parse_one(encode_hello(HelloData{}));
  EXPECT_EQ(m->payload_as_Hello()->token(), nullptr);
  EXPECT_TRUE(m->payload_as_Hello()->want_frames());
}

SceneInfoData sample_scene() {
  SceneInfoData s;
  s.domain = Box3f{{-1, 0, 0.5f}, {2, 3, 4}};
  s.particle_count = 12345;
  s.particle_radius = 0.02f;
  s.field_function = wire::FieldFunction::InverseSquare;
  s.iso_level = 0.4f;
  s.frame_rate = 30;
  s.scene_name = "dam_break";
  s.source = wire::Source::Replay;
  s.encoding = wire::Encoding::Q16;
  s.field_radius_scale = 3.0f;
  s.start_time = 0.5;
  s.end_time = 10.25;
  s.control_allowed = true;
  // A tetrahedron obstacle.
  s.obstacles.push_back({{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}});
  s.material = FluidLookData{"milk", {0.95f, 0.94f, 0.9f}, 0.05f, 800.0f};
  return s;
}

TEST(Messages, WelcomeRoundTrip) {
  const SceneInfoData scene = sample_scene();
  const auto* m = parse_one(encode_welcome("lab-server", scene, 9));
  ASSERT_EQ(m->payload_type(), wire::Payload::Welcome);
  const auto* w = m->payload_as_Welcome();
  EXPECT_EQ(w->protocol_version(), 9u);
  EXPECT_EQ(w->server_name()->str(), "lab-server");
  ASSERT_NE(w->scene(), nullptr);
  EXPECT_EQ(to_scene_info_data(*w->scene()), scene);
}

TEST(Messages, SceneInfoRoundTrip) {
  const auto* m = parse_one(encode_scene_info(sample_scene()));
  ASSERT_EQ(m->payload_type(), wire::Payload::SceneInfo);
  EXPECT_EQ(to_scene_info_data(*m->payload_as_SceneInfo()), sample_scene());
}

TEST(Messages, ObstacleMeshesThatDoNotFitTogetherAreLeftOut) {
  SceneInfoData scene = sample_scene();
  const ObstacleMeshData good = scene.obstacles[0];
  ObstacleMeshData index_out_of_range = good, ragged = good, not_finite = good, no_triangles = good;
  index_out_of_range.indices[4] = 4;
  ragged.positions.pop_back();
  not_finite.positions[5] = std::nanf("");
  no_triangles.indices.clear();
  scene.obstacles = {index_out_of_range, good, ragged, not_finite, no_triangles};
  const auto* m = parse_one(encode_scene_info(scene));
  const SceneInfoData decoded = to_scene_info_data(*m->payload_as_SceneInfo());
  ASSERT_EQ(decoded.obstacles.size(), 1u);
  EXPECT_EQ(decoded.obstacles[0], good);
}

TEST(Messages, AFluidLookOutOfRangeIsClampedAndAnAbsentOneStaysAbsent) {
  SceneInfoData scene = sample_scene();
  scene.material = FluidLookData{"odd", {2.0f, -1.0f, std::nanf("")}, 7.0f, -3.0f};
  const auto* m = parse_one(encode_scene_info(scene));
  const auto look = to_scene_info_data(*m->payload_as_SceneInfo()).material;
  ASSERT_TRUE(look.has_value());
  EXPECT_EQ(look->colour, (Vec3f{1.0f, 0.0f, FluidLookData{}.colour.z}));
  EXPECT_EQ(look->reflectivity, 1.0f);
  EXPECT_EQ(look->absorption, 0.0f);
  scene.material.reset();
  EXPECT_FALSE(to_scene_info_data(*parse_one(encode_scene_info(scene))->payload_as_SceneInfo()).material.has_value());
}

TEST(Messages, FrameF32FromStructureOfArrays) {
  const std::vector<float> x{0.1f, 0.2f, 0.3f}, y{1, 2, 3}, z{-1, -2, -3}, speed{4, 5, 6};
  ParticleView view{x, y, z, 0.05f, {}, speed};
  FrameEncoding enc;
  enc.include_speed = true;
  const auto* m = parse_one(encode_frame(FrameHeader{42, 1.5, 777}, view, enc));
  ASSERT_EQ(m->payload_type(), wire::Payload::Frame);
  const auto* f = m->payload_as_Frame();
  EXPECT_EQ(f->sequence(), 42u);
  EXPECT_DOUBLE_EQ(f->sim_time(), 1.5);
  EXPECT_EQ(f->send_time_ns(), 777);
  ASSERT_NE(f->particles(), nullptr);
  ASSERT_EQ(f->particles()->size(), 3u);
  for (flatbuffers::uoffset_t i = 0; i < 3; ++i) {
    EXPECT_EQ(f->particles()->Get(i)->x(), x[i]);
    EXPECT_EQ(f->particles()->Get(i)->y(), y[i]);
    EXPECT_EQ(f->particles()->Get(i)->z(), z[i]);
    EXPECT_EQ(f->particles()->Get(i)->radius(), 0.05f);
    EXPECT_EQ(f->speed()->Get(i), speed[i]);
  }
  EXPECT_EQ(f->particles_q16(), nullptr);
}

TEST(Messages, FrameParticlesAreSixteenByteTexelsAlignedInTheBuffer) {
  static_assert(sizeof(wire::Particle) == 16 && alignof(wire::Particle) == 16);
  const std::vector<wire::Particle> ps(5, wire::Particle(1, 2, 3, 4));
  const SharedBuffer buffer = encode_frame(FrameHeader{1, 0, 1}, ps);
  const auto* f = parse_one(buffer)->payload_as_Frame();
  const auto offset = reinterpret_cast<const std::uint8_t*>(f->particles()->data()) -
                      buffer->bytes().data();
  EXPECT_EQ(offset % 16, 0) << "particles must start on a texel boundary for a one-copy upload";
}

TEST(Messages, SpeedIsOmittedUnlessAsked) {
  const std::vector<float> x{0}, speed{3};
  ParticleView view{x, x, x, 0.1f, {}, speed};
  const auto* f = parse_one(encode_frame(FrameHeader{}, view))->payload_as_Frame();
  EXPECT_EQ(f->speed(), nullptr);
  EXPECT_NE(f->send_time_ns(), 0) << "send time 0 means stamp with the wall clock";
}

TEST(Messages, FrameQ16DecodesWithinHalfAStep) {
  const Box3f box{{-1, 0, 0}, {3, 2, 1}};
  std::vector<wire::Particle> ps;
  for (int i = 0; i < 1000; ++i) {
    const float t = static_cast<float>(i) / 999.0f;
    ps.emplace_back(-1 + 4 * t, 2 * t * t, std::sin(t * 3.0f) * 0.5f + 0.5f, 0.03f);
  }
  FrameEncoding enc{wire::Encoding::Q16, box, false};
  const auto* f = parse_one(encode_frame(FrameHeader{3, 0, 1}, ps, enc))->payload_as_Frame();
  ASSERT_NE(f->particles_q16(), nullptr);
  EXPECT_EQ(f->particles(), nullptr);
  std::vector<wire::Particle> decoded;
  decode_particles(*f, decoded);
  ASSERT_EQ(decoded.size(), ps.size());
  const float half_step[3] = {4.0f / 65535 / 2, 2.0f / 65535 / 2, 1.0f / 65535 / 2};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    // Half a quantisation step, plus float32 rounding of the coordinates themselves.
    EXPECT_LE(std::fabs(decoded[i].x() - ps[i].x()), half_step[0] * 1.01f + 1e-6f);
    EXPECT_LE(std::fabs(decoded[i].y() - ps[i].y()), half_step[1] * 1.01f + 1e-6f);
    EXPECT_LE(std::fabs(decoded[i].z() - ps[i].z()), half_step[2] * 1.01f + 1e-6f);
    EXPECT_NEAR(decoded[i].radius(), 0.03f, 1e-6f);
  }
  EXPECT_EQ(particle_count(*f), ps.size());
}

TEST(Messages, Q16ClampsOutsideTheBoxAndSurvivesNaN) {
  EXPECT_EQ(quantize_q16(-5.0f, 0.0f, 1.0f), 0);
  EXPECT_EQ(quantize_q16(5.0f, 0.0f, 1.0f), 65535);
  EXPECT_EQ(quantize_q16(std::nanf(""), 0.0f, 1.0f), 0);
  EXPECT_EQ(quantize_q16(0.5f, 1.0f, 1.0f), 0) << "an empty box quantises to its corner";
}

TEST(Messages, ControlAckErrorByeRoundTrip) {
  {
    const auto* c = parse_one(encode_control(wire::ControlAction::Seek, 2.5, 11))->payload_as_Control();
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->action(), wire::ControlAction::Seek);
    EXPECT_DOUBLE_EQ(c->seek_time(), 2.5);
    EXPECT_EQ(c->request_id(), 11u);
  }
  {
    const auto* a = parse_one(encode_control_ack(11, wire::ControlAction::Pause, 3.25, true))
                        ->payload_as_ControlAck();
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->request_id(), 11u);
    EXPECT_EQ(a->action(), wire::ControlAction::Pause);
    EXPECT_DOUBLE_EQ(a->sim_time(), 3.25);
    EXPECT_TRUE(a->paused());
  }
  {
    const auto* e = parse_one(encode_error(wire::ErrorCode::ServerFull, "server full (8 clients)"))
                        ->payload_as_Error();
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->code(), wire::ErrorCode::ServerFull);
    EXPECT_EQ(e->message()->str(), "server full (8 clients)");
  }
  {
    const auto* b = parse_one(encode_bye("shutting down"))->payload_as_Bye();
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->reason()->str(), "shutting down");
  }
}

TEST(Messages, PayloadNames) {
  EXPECT_EQ(payload_name(wire::Payload::Frame), "Frame");
  EXPECT_EQ(payload_name(static_cast<wire::Payload>(200)), "unknown");
}

}  // namespace
}  // namespace fluidcast
