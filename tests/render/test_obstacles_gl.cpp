// Obstacles on screen: the scene's meshes are drawn by both renderers, hide the fluid behind them,
// and are absent when the scene has none. Pixels are read back from a real EGL context.
#include <gtest/gtest.h>

#include <memory>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "platform/egl_context.hpp"
#include "protocol/message_parser.hpp"
#include "render/metaball_renderer.hpp"
#include "render/obstacle_meshes.hpp"
#include "render/offscreen_target.hpp"
#include "render/screen_space_renderer.hpp"

namespace fluidcast::render {
namespace {

constexpr int kWidth = 240, kHeight = 180;

/// An axis-aligned box as an obstacle mesh (counter-clockwise from outside).
ObstacleMeshData box_mesh(glm::vec3 lo, glm::vec3 hi) {
  ObstacleMeshData m;
  for (int c = 0; c < 8; ++c)
    m.positions.insert(m.positions.end(), {c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z});
  m.indices = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  // Turn any triangle facing the centre outwards.
  const auto at = [&](std::uint32_t i) { return glm::vec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]); };
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const glm::vec3 a = at(m.indices[t]), b = at(m.indices[t + 1]), c = at(m.indices[t + 2]);
    if (glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0f - 0.5f * (lo + hi)) < 0) std::swap(m.indices[t + 1], m.indices[t + 2]);
  }
  return m;
}

TEST(ObstacleMeshes, SmoothNormalsPointOutOfTheMesh) {
  const auto cube = box_mesh({0, 0, 0}, {1, 1, 1});
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  obstacle_vertices({cube, cube}, vertices, indices);
  ASSERT_EQ(vertices.size(), 2u * 8 * 6);
  ASSERT_EQ(indices.size(), 2u * 36);
  EXPECT_EQ(indices[36], 8u);  // the second mesh's vertices follow the first's
  for (std::size_t v = 0; v < 16; ++v) {
    const glm::vec3 p(vertices[6 * v], vertices[6 * v + 1], vertices[6 * v + 2]);
    const glm::vec3 n(vertices[6 * v + 3], vertices[6 * v + 4], vertices[6 * v + 5]);
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
    // A corner's normal is the area-weighted mean of its faces' (one or two triangles of each):
    // out of the cube along every axis.
    for (int k = 0; k < 3; ++k) EXPECT_GT(n[k] * (p[k] - 0.5f), 0.1f) << v << " axis " << k;
  }
}

class ObstaclesGl : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    context_ = platform::EglContext::create(error).release();
    ASSERT_NE(context_, nullptr) << error;
    metaballs_ = MetaballRenderer::create(error).release();
    ASSERT_NE(metaballs_, nullptr) << error;
    screen_space_ = ScreenSpaceRenderer::create(error).release();
    ASSERT_NE(screen_space_, nullptr) << error;
    target_ = new OffscreenTarget(kWidth, kHeight);
  }
  static void TearDownTestSuite() {
    delete target_;
    delete screen_space_;
    delete metaballs_;
    delete context_;
  }

  /// Renders a sheet of particles at z = 0.5 with the scene's obstacles; returns RGBA8 top row first.
  template <class Renderer>
  static std::vector<std::uint8_t> render(Renderer& renderer, const SceneInfoData& scene, const OrbitCamera& camera) {
    std::vector<wire::Particle> particles;
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) particles.emplace_back(0.3f + 0.05f * static_cast<float>(i), 0.3f + 0.05f * static_cast<float>(j), 0.5f, 0.05f);
    const auto bytes = encode_frame(FrameHeader{1, 0.0, 0}, particles);
    renderer.set_scene(scene);
    renderer.update(*message_root(bytes->bytes())->payload_as_Frame());
    target_->bind();
    renderer.draw(camera, kWidth, kHeight);
    return target_->read_rgba();
  }

  static platform::EglContext* context_;
  static MetaballRenderer* metaballs_;
  static ScreenSpaceRenderer* screen_space_;
  static OffscreenTarget* target_;
};
platform::EglContext* ObstaclesGl::context_ = nullptr;
MetaballRenderer* ObstaclesGl::metaballs_ = nullptr;
ScreenSpaceRenderer* ObstaclesGl::screen_space_ = nullptr;
OffscreenTarget* ObstaclesGl::target_ = nullptr;

TEST_F(ObstaclesGl, ABoxInFrontHidesTheFluidInBothRenderers) {
  SceneInfoData scene;
  scene.domain = {{0, 0, 0}, {1, 1, 1}};
  scene.particle_radius = 0.05f;
  OrbitCamera camera;
  camera.orbiting = false;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  camera.azimuth = 0;
  camera.elevation = 0;
  // A slab between the camera and the particles' centre, and one pixel column through both.
  const glm::vec3 eye = camera.position();
  const glm::vec3 towards = glm::normalize(glm::vec3(0.5f) - eye);
  const glm::vec3 slab_centre = glm::vec3(0.5f) + 0.3f * (eye - glm::vec3(0.5f)) / glm::length(eye - glm::vec3(0.5f));
  ASSERT_GT(glm::dot(slab_centre - glm::vec3(0.5f), -towards), 0.0f);
  scene.obstacles.push_back(box_mesh(slab_centre - glm::vec3(0.08f), slab_centre + glm::vec3(0.08f)));
  const glm::vec4 clip = camera.projection(static_cast<float>(kWidth) / kHeight) * camera.view() * glm::vec4(slab_centre, 1.0f);
  const int px = static_cast<int>((clip.x / clip.w * 0.5f + 0.5f) * kWidth);
  const int py = kHeight - 1 - static_cast<int>((clip.y / clip.w * 0.5f + 0.5f) * kHeight);
  const auto pixel = [&](const std::vector<std::uint8_t>& rgba) {
    const std::size_t at = 4 * (static_cast<std::size_t>(py) * kWidth + px);
    return glm::ivec3(rgba[at], rgba[at + 1], rgba[at + 2]);
  };
  SceneInfoData bare = scene;
  bare.obstacles.clear();
  for (int r = 0; r < 2; ++r) {
    SCOPED_TRACE(r == 0 ? "metaballs" : "screen-space");
    const auto with = r == 0 ? render(*metaballs_, scene, camera) : render(*screen_space_, scene, camera);
    const auto without = r == 0 ? render(*metaballs_, bare, camera) : render(*screen_space_, bare, camera);
    // Without the box the column shows the fluid (blue over red); with it, the box's clay (red over blue).
    EXPECT_GT(pixel(without).b, pixel(without).r + 30) << pixel(without).r << " " << pixel(without).b;
    EXPECT_GT(pixel(with).r, pixel(with).b + 30) << pixel(with).r << " " << pixel(with).b;
  }
}

}  // namespace
}  // namespace fluidcast::render
