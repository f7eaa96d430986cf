// The screen-space renderer on a real GL context against exact geometry: the smoothed depth of a
// lone sphere and of a plane of particles lies within a quarter radius of the exact surface and
// the normals within 10 degrees, away from the edges; a slab's thickness is its depth; each filter
// (narrow-range, bilateral) passes on its own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "platform/egl_context.hpp"
#include "protocol/message_parser.hpp"
#include "render/metaball_renderer.hpp"
#include "render/offscreen_target.hpp"
#include "render/screen_space_renderer.hpp"
#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast::render {
namespace {

constexpr int kWidth = 320, kHeight = 240;

struct Frame {
  SharedBuffer bytes;
  const wire::Frame* frame = nullptr;
};

Frame make_frame(const std::vector<glm::vec3>& centres, float radius) {
  std::vector<wire::Particle> particles;
  for (const auto& c : centres) particles.emplace_back(c.x, c.y, c.z, radius);
  Frame f;
  f.bytes = encode_frame(FrameHeader{1, 0.0, 0}, particles);
  f.frame = message_root(f.bytes->bytes())->payload_as_Frame();
  return f;
}

SceneInfoData unit_scene(float radius) {
  SceneInfoData scene;
  scene.domain = {{0, 0, 0}, {1, 1, 1}};
  scene.particle_radius = radius;
  return scene;
}

// The exact ray of a pixel (bottom-up coordinates, through its centre) in eye space.
glm::vec3 eye_ray(const glm::mat4& inverse_projection, int x, int y) {
  const glm::vec2 ndc{(static_cast<float>(x) + 0.5f) / kWidth * 2 - 1, (static_cast<float>(y) + 0.5f) / kHeight * 2 - 1};
  const glm::vec4 e = inverse_projection * glm::vec4(ndc, -1, 1);
  return glm::normalize(glm::vec3(e) / e.w);
}

double degrees_between(glm::vec3 a, glm::vec3 b) {
  return glm::degrees(std::acos(std::clamp<double>(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)));
}

class ScreenSpace : public ::testing::TestWithParam<DepthFilter> {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    context_ = platform::EglContext::create(error).release();
    ASSERT_NE(context_, nullptr) << error;
    renderer_ = ScreenSpaceRenderer::create(error).release();
    ASSERT_NE(renderer_, nullptr) << error;
    target_ = new OffscreenTarget(kWidth, kHeight);
  }
  static void TearDownTestSuite() {
    delete target_;
    delete renderer_;
    delete context_;
  }
  void SetUp() override {
    ASSERT_NE(renderer_, nullptr);
    renderer_->settings() = ScreenSpaceSettings{};
    renderer_->settings().filter = GetParam();
    camera_ = OrbitCamera{};
    camera_.orbiting = false;
  }
  void render(const SceneInfoData& scene, const Frame& frame) {
    renderer_->set_scene(scene);
    renderer_->update(*frame.frame);
    target_->bind();
    renderer_->draw(camera_, kWidth, kHeight);
    projection_ = camera_.projection(static_cast<float>(kWidth) / kHeight);
    view_ = camera_.view();
  }

  static platform::EglContext* context_;
  static ScreenSpaceRenderer* renderer_;
  static OffscreenTarget* target_;
  OrbitCamera camera_;
  glm::mat4 projection_{1}, view_{1};
};
platform::EglContext* ScreenSpace::context_ = nullptr;
ScreenSpaceRenderer* ScreenSpace::renderer_ = nullptr;
OffscreenTarget* ScreenSpace::target_ = nullptr;

TEST_P(ScreenSpace, LoneSphereDepthAndNormalsMatchTheExactSphere) {
  const float r = 0.08f;
  const glm::vec3 centre{0.5f, 0.5f, 0.5f};
  camera_.target = centre;
  camera_.distance = 1.2f;
  render(unit_scene(r), make_frame({centre}, r));
  const float radius = renderer_->drawn_radius(r);
  ASSERT_GT(radius, 0.3f * r);
  const auto depth = renderer_->read_smoothed_depth();
  const auto normals = renderer_->read_normals();
  const glm::mat4 inverse = glm::inverse(projection_);
  const glm::vec3 c = glm::vec3(view_ * glm::vec4(centre, 1));
  int interior = 0, covered_exact = 0, covered = 0, coverage_mismatch = 0;
  double worst_depth = 0, worst_angle = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kWidth + x;
      const glm::vec3 dir = eye_ray(inverse, x, y);
      const float b = glm::dot(dir, c), disc = b * b - (glm::dot(c, c) - radius * radius);
      const bool hit = disc >= 0;
      covered_exact += hit;
      covered += depth[i] > 0;
      coverage_mismatch += hit != (depth[i] > 0);
      if (!hit) continue;
      // Away from the silhouette: the ray passes within 0.6 radii of the centre.
      const float miss = std::sqrt(std::max(0.0f, glm::dot(c, c) - b * b));
      if (miss > 0.6f * radius) continue;
      ++interior;
      const glm::vec3 exact = (b - std::sqrt(disc)) * dir;
      worst_depth = std::max<double>(worst_depth, std::abs(depth[i] - -exact.z));
      const glm::vec3 n{normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]};
      worst_angle = std::max(worst_angle, degrees_between(n, exact - c));
    }
  std::printf("%s: lone sphere, %d interior pixels, worst depth error %.3f radii, worst normal %.1f deg, "
              "coverage %d vs %d exact\n",
              depth_filter_name(GetParam()), interior, worst_depth / radius, worst_angle, covered, covered_exact);
  ASSERT_GT(interior, 200) << "the sphere should cover a good patch of the image";
  EXPECT_LE(worst_depth, 0.25 * radius);
  EXPECT_LE(worst_angle, 10.0);
  // The silhouette itself is exact (the depth pass intersects rays with the sphere).
  EXPECT_LE(coverage_mismatch, covered_exact / 50) << covered << " pixels drawn, " << covered_exact << " exact";
}

TEST_P(ScreenSpace, PlaneOfParticlesIsSmoothedToThePlane) {
  const float r = 0.02f;
  render(unit_scene(r), make_frame({}, r));  // the drawn radius needs the scene
  const float radius = renderer_->drawn_radius(r);
  // One layer at spacing one drawn radius: the spheres' tops form the plane y0 + radius, with
  // dips of 0.29 radii between them that the smoothing must flatten.
  const float y0 = 0.3f;
  std::vector<glm::vec3> centres;
  for (float x = 0.1f; x <= 0.9f; x += radius)
    for (float z = 0.1f; z <= 0.9f; z += radius) centres.push_back({x, y0, z});
  camera_.target = {0.5f, y0, 0.5f};
  camera_.elevation = 0.9f;
  camera_.distance = 1.3f;
  render(unit_scene(r), make_frame(centres, r));
  const auto depth = renderer_->read_smoothed_depth();
  const auto normals = renderer_->read_normals();
  const glm::mat4 inverse = glm::inverse(projection_);
  const glm::mat4 inverse_view = glm::inverse(view_);
  const glm::vec3 eye = glm::vec3(inverse_view * glm::vec4(0, 0, 0, 1));
  const glm::vec3 up_eye = glm::vec3(view_ * glm::vec4(0, 1, 0, 0));
  const float plane = y0 + radius;
  int interior = 0;
  double worst_depth = 0, worst_angle = 0, sum_error = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kWidth + x;
      const glm::vec3 dir = eye_ray(inverse, x, y);
      const glm::vec3 world_dir = glm::vec3(inverse_view * glm::vec4(dir, 0));
      if (world_dir.y >= 0) continue;
      const float t = (plane - eye.y) / world_dir.y;
      const glm::vec3 p = eye + t * world_dir;
      // Away from the image's edges (where the layer is cut off) and from the layer's own, by three
      // drawn radii.
      if (x < 16 || y < 16 || x >= kWidth - 16 || y >= kHeight - 16) continue;
      if (p.x < 0.1f + 3 * radius || p.x > 0.9f - 3 * radius || p.z < 0.1f + 3 * radius || p.z > 0.9f - 3 * radius)
        continue;
      ++interior;
      const double exact = -(t * dir).z;
      const double error = depth[i] > 0 ? std::abs(depth[i] - exact) : 1e9;
      worst_depth = std::max(worst_depth, error);
      sum_error += std::min(error, 1.0);
      const glm::vec3 n{normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]};
      worst_angle = std::max(worst_angle, degrees_between(n, up_eye));
    }
  std::printf("%s: plane, %d interior pixels, worst depth error %.3f radii (mean %.3f), worst normal %.1f deg\n",
              depth_filter_name(GetParam()), interior, worst_depth / radius, sum_error / interior / radius, worst_angle);
  ASSERT_GT(interior, 5000);
  EXPECT_LE(worst_depth, 0.25 * radius);
  EXPECT_LE(worst_angle, 10.0);
}

TEST_P(ScreenSpace, SlabThicknessIsItsDepth) {
  const float s = 0.02f;  // spacing = the scene's particle radius: one particle per s^3
  const int layers = 10;
  std::vector<glm::vec3> centres;
  for (int j = 0; j < layers; ++j)
    for (float x = 0.2f; x <= 0.8f; x += s)
      for (float z = 0.2f; z <= 0.8f; z += s) centres.push_back({x, 0.1f + (static_cast<float>(j) + 0.5f) * s, z});
  camera_.target = {0.5f, 0.2f, 0.5f};
  camera_.elevation = 1.5f;  // nearly straight down
  camera_.distance = 1.6f;
  render(unit_scene(s), make_frame(centres, s));
  const auto thickness = renderer_->read_thickness();
  const glm::mat4 inverse = glm::inverse(projection_);
  const glm::mat4 inverse_view = glm::inverse(view_);
  const glm::vec3 eye = glm::vec3(inverse_view * glm::vec4(0, 0, 0, 1));
  const double depth = static_cast<double>(layers) * s;
  double sum = 0, expected = 0;
  int pixels = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const glm::vec3 world_dir = glm::vec3(inverse_view * glm::vec4(eye_ray(inverse, x, y), 0));
      const float t = (0.1f + static_cast<float>(layers) * s - eye.y) / world_dir.y;
      const glm::vec3 p = eye + t * world_dir;
      if (p.x < 0.3f || p.x > 0.7f || p.z < 0.3f || p.z > 0.7f) continue;  // away from the edges
      sum += thickness[static_cast<std::size_t>(y) * kWidth + x];
      expected += depth / -world_dir.y;  // the slant path through the slab
      ++pixels;
    }
  std::printf("slab: %d pixels, mean thickness %.4f m against %.4f m\n", pixels, sum / pixels, expected / pixels);
  ASSERT_GT(pixels, 2000);
  EXPECT_NEAR(sum / expected, 1.0, 0.10);
}

// The particle pass on the GL (point sprites) and on the CPU (splatted by threads, the default on
// llvmpipe) give the same depth and thickness: the same rays, the same spheres.
TEST_P(ScreenSpace, CpuAndGlParticlePassesAgree) {
  const float r = 0.02f;
  std::vector<glm::vec3> centres;
  for (int i = 0; i < 400; ++i)
    centres.push_back({0.2f + 0.6f * std::fmod(0.618f * static_cast<float>(i), 1.0f),
                       0.2f + 0.6f * std::fmod(0.377f * static_cast<float>(i), 1.0f),
                       0.2f + 0.6f * std::fmod(0.853f * static_cast<float>(i), 1.0f)});
  const Frame frame = make_frame(centres, r);
  std::vector<float> depth[2], thickness[2];
  int i = 0;
  for (const ParticlePass pass : {ParticlePass::gl, ParticlePass::cpu}) {
    renderer_->settings().particle_pass = pass;
    render(unit_scene(r), frame);
    depth[i] = renderer_->read_raw_depth();
    thickness[i] = renderer_->read_thickness();
    ++i;
  }
  // Near a sphere's rim the hit is sqrt-sensitive to the rounding of the discriminant (the GL's
  // and the CPU's float operations differ): a tenth of the drawn radius.
  const double tolerance = 0.1 * renderer_->drawn_radius(r);
  std::size_t covered = 0, differ = 0, big = 0;
  double worst_thickness = 0;
  for (std::size_t k = 0; k < depth[0].size(); ++k) {
    covered += depth[0][k] > 0;
    if ((depth[0][k] > 0) != (depth[1][k] > 0)) {
      ++differ;  // a ray grazing a sphere: either side of the rounding
      continue;
    }
    if (std::abs(depth[0][k] - depth[1][k]) > tolerance) {
      ++big;
      continue;
    }
    worst_thickness = std::max<double>(worst_thickness, std::abs(thickness[0][k] - thickness[1][k]));
  }
  std::printf("particle passes: %zu pixels covered, coverage differs on %zu, depth on %zu\n", covered, differ, big);
  ASSERT_GT(covered, 5000u);
  // On llvmpipe the sprites differ from the exact rays on a handful of pixels (3 of 5600 here,
  // 2026-12-17: a nearer or farther sphere at a sprite's edge; the CPU pass matches a brute-force
  // search over all spheres there). Everywhere else both are the same within the tolerance.
  EXPECT_LE(differ, covered / 500);
  EXPECT_LE(big, covered / 500);
  // A grazing chord is sqrt-sensitive to the rounding of its discriminant.
  EXPECT_LE(worst_thickness, 0.05 * r);
}

// After the CPU particle pass the CPU's threads smooth the depth with their own copy of the
// shader's filter: on the same raw depth both give the same smoothed depth, to float rounding
// (exp and the division may differ by an ulp), with large spheres and a wide filter (about the
// largest half-width, 12 pixels) and with small ones (the narrowest, 1 pixel).
TEST_P(ScreenSpace, CpuSmoothingMatchesTheShader) {
  std::vector<glm::vec3> centres;
  for (int i = 0; i < 600; ++i)
    centres.push_back({0.1f + 0.8f * std::fmod(0.618f * static_cast<float>(i), 1.0f),
                       0.1f + 0.8f * std::fmod(0.377f * static_cast<float>(i), 1.0f),
                       0.1f + 0.8f * std::fmod(0.853f * static_cast<float>(i), 1.0f)});
  for (const float r : {0.06f, 0.01f}) {
    const Frame frame = make_frame(centres, r);
    renderer_->settings().particle_pass = ParticlePass::cpu;
    renderer_->settings().sigma_radii = r > 0.05f ? 1.0f : 0.2f;  // the close-up reaches max_half_width
    std::vector<float> smoothed[2];
    for (const bool on_gl : {true, false}) {
      renderer_->settings().smooth_on_gl = on_gl;
      render(unit_scene(r), frame);
      smoothed[on_gl ? 0 : 1] = renderer_->read_smoothed_depth();
    }
    std::size_t fluid = 0, differ = 0;
    double worst = 0;
    for (std::size_t k = 0; k < smoothed[0].size(); ++k) {
      fluid += smoothed[0][k] > 0;
      const double d = std::abs(smoothed[0][k] - smoothed[1][k]);
      worst = std::max(worst, d / std::max(1e-6f, smoothed[0][k]));
      differ += d > 1e-5 * smoothed[0][k] ? 1 : 0;
    }
    std::printf("radius %.2f: %zu fluid pixels, smoothed depth differs on %zu (worst %.2g relative)\n", r, fluid,
                differ, worst);
    EXPECT_GT(fluid, 2000u);
    EXPECT_EQ(differ, 0u);
  }
}

// The two renderers on the same dam-break frame (the shipped scene after 0.5 s, splashing on the
// far wall): where both show fluid, the surfaces lie within half a particle radius of each other
// on average, and their coverage differs on at most 3 % of the pixels.
TEST_P(ScreenSpace, AgreesWithTheMetaballSurfaceOnADamBreakFrame) {
  // Simulated once for both filters.
  static const auto [info, particles] = [] {
    const auto scene = scene::load_scene("dam_break");
    sph::Solver solver(scene);
    while (solver.time() < 0.5) solver.advance_frame();
    std::pair<SceneInfoData, std::vector<wire::Particle>> out{scene::scene_info(scene, solver.size()), {}};
    for (std::size_t i = 0; i < solver.size(); ++i)
      out.second.emplace_back(solver.x()[i], solver.y()[i], solver.z()[i], out.first.particle_radius);
    return out;
  }();
  Frame frame;
  frame.bytes = encode_frame(FrameHeader{1, 0.5, 0}, particles);
  frame.frame = message_root(frame.bytes->bytes())->payload_as_Frame();
  camera_.frame_box({info.domain.min.x, info.domain.min.y, info.domain.min.z},
                    {info.domain.max.x, info.domain.max.y, info.domain.max.z});
  camera_.orbiting = false;

  std::string error;
  auto metaballs = MetaballRenderer::create(error);
  ASSERT_NE(metaballs, nullptr) << error;
  metaballs->set_scene(info);
  metaballs->settings().draw_box = false;
  metaballs->settings().grid = 160;  // fine enough that the grid's own error is small next to the gate
  metaballs->update(*frame.frame);
  target_->bind();
  metaballs->draw(camera_, kWidth, kHeight);
  std::vector<float> window_depth(static_cast<std::size_t>(kWidth) * kHeight);
  glReadPixels(0, 0, kWidth, kHeight, GL_DEPTH_COMPONENT, GL_FLOAT, window_depth.data());

  renderer_->settings().draw_box = false;
  render(info, frame);
  const auto depth = renderer_->read_smoothed_depth();
  const float radius = info.particle_radius;
  // Window depth to eye depth: d = B / (ndc + A) for glm's perspective.
  const float a = projection_[2][2], b = projection_[3][2];
  int both = 0, only_one = 0;
  double difference = 0;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const bool metaball = window_depth[i] < 1.0f;
    const bool screen = depth[i] > 0;
    if (metaball != screen) ++only_one;
    if (!metaball || !screen) continue;
    ++both;
    const float eye = b / ((2 * window_depth[i] - 1) + a);
    difference += std::abs(depth[i] - eye);
  }
  const double mean = difference / both;
  std::printf("%s: dam break, %d pixels in both, mean depth difference %.3f particle radii, coverage differs on "
              "%.2f %% of %zu\n",
              depth_filter_name(GetParam()), both, mean / radius, 100.0 * only_one / double(depth.size()), depth.size());
  ASSERT_GT(both, 2000);
  EXPECT_LE(mean, 0.5 * radius);
  EXPECT_LE(only_one, 0.03 * static_cast<double>(depth.size()));
}

INSTANTIATE_TEST_SUITE_P(Filters, ScreenSpace, ::testing::Values(DepthFilter::narrow_range, DepthFilter::bilateral),
                         [](const auto& param_info) {
                           return std::string(param_info.param == DepthFilter::narrow_range ? "NarrowRange" : "Bilateral");
                         });

}  // namespace
}  // namespace fluidcast::render
