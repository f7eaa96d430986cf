// Obstacles on screen: the scene's meshes are drawn by both renderers, hide the fluid behind them,
// and are absent when the scene has none. Pixels are read back from a real EGL context.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "platform/egl_context.hpp"
#include "protocol/message_parser.hpp"
#include "render/metaball_renderer.hpp"
#include "render/obstacle_meshes.hpp"
#include "render/offscreen_target.hpp"
#include "render/screen_space_renderer.hpp"
#include "scene/scene.hpp"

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

namespace fluidcast::render {
namespace {

/// The shipped material scenes' looks drawn over the same thin sheet of fluid above a slab
/// obstacle, by the screen-space renderer (the one with thickness, hence translucency).
class MaterialLooksGl : public ObstaclesGl {
 protected:
  struct Picture {
    std::vector<std::uint8_t> rgba;
    glm::dvec3 mean_fluid{0};  // mean change of colour over the pixels the fluid changed
    glm::ivec3 centre{0};
  };

  static SceneInfoData scene_with(const std::optional<FluidLookData>& look, bool slab) {
    SceneInfoData scene;
    scene.domain = {{0, 0, 0}, {1, 1, 1}};
    scene.particle_radius = 0.02f;
    if (slab) scene.obstacles.push_back(box_mesh({0.15f, 0.3f, 0.15f}, {0.85f, 0.4f, 0.85f}));
    scene.material = look;
    return scene;
  }

  static OrbitCamera camera() {
    OrbitCamera c;
    c.orbiting = false;
    c.frame_box({0, 0, 0}, {1, 1, 1});
    c.azimuth = 0.3f;
    c.elevation = 0.9f;
    return c;
  }

  /// A sheet one particle thick at y = 0.45 over the slab, or none.
  static Picture draw(const std::optional<FluidLookData>& look, bool fluid, bool slab,
                      const std::vector<std::uint8_t>* bare) {
    std::vector<wire::Particle> particles;
    if (fluid)
      for (int k = 0; k < 21; ++k)
        for (int i = 0; i < 21; ++i)
          particles.emplace_back(0.3f + 0.02f * static_cast<float>(i), 0.45f, 0.3f + 0.02f * static_cast<float>(k), 0.02f);
    else
      particles.emplace_back(0.5f, 0.95f, 0.5f, 0.001f);  // a speck out of the way
    const auto bytes = encode_frame(FrameHeader{1, 0.0, 0}, particles);
    screen_space_->set_scene(scene_with(look, slab));
    screen_space_->update(*message_root(bytes->bytes())->payload_as_Frame());
    target_->bind();
    screen_space_->draw(camera(), kWidth, kHeight);
    Picture p;
    p.rgba = target_->read_rgba();
    const auto c = camera();
    const glm::vec4 clip = c.projection(static_cast<float>(kWidth) / kHeight) * c.view() * glm::vec4(0.5f, 0.45f, 0.5f, 1.0f);
    const int px = static_cast<int>((clip.x / clip.w * 0.5f + 0.5f) * kWidth);
    const int py = kHeight - 1 - static_cast<int>((clip.y / clip.w * 0.5f + 0.5f) * kHeight);
    const std::size_t at = 4 * (static_cast<std::size_t>(py) * kWidth + px);
    p.centre = {p.rgba[at], p.rgba[at + 1], p.rgba[at + 2]};
    if (bare != nullptr) {
      int count = 0;
      for (std::size_t k = 0; k < p.rgba.size(); k += 4) {
        const int d = std::abs(p.rgba[k] - (*bare)[k]) + std::abs(p.rgba[k + 1] - (*bare)[k + 1]) +
                      std::abs(p.rgba[k + 2] - (*bare)[k + 2]);
        if (d < 12) continue;
        // What the fluid adds over what lies behind it (a translucent fluid's own colour is
        // mixed with the background's).
        p.mean_fluid += glm::dvec3(p.rgba[k], p.rgba[k + 1], p.rgba[k + 2]) -
                        glm::dvec3((*bare)[k], (*bare)[k + 1], (*bare)[k + 2]);
        ++count;
      }
      if (count > 0) p.mean_fluid /= count;
    }
    return p;
  }
};

glm::dvec3 chromaticity(glm::dvec3 c) { return c / std::max(1e-9, c.r + c.g + c.b); }

TEST_F(MaterialLooksGl, EachMaterialsColourAndTranslucencyShowAsItsSceneSays) {
  const char* names[] = {"milk_bunny", "mucus_bunny", "slime_bunny"};
  std::vector<FluidLookData> looks;
  for (const char* name : names) {
    const auto scene = scene::load_scene(name);
    ASSERT_TRUE(scene.material.has_value()) << name;
    looks.push_back(*scene.material);
  }
  // Over the background: the fluid's mean colour.
  const auto empty = draw(std::nullopt, false, false, nullptr);
  std::vector<Picture> pictures, over_slab;
  for (const auto& look : looks) pictures.push_back(draw(look, true, false, &empty.rgba));
  // Over the slab: what shows at the sheet's centre.
  const auto bare = draw(std::nullopt, false, true, nullptr);
  for (const auto& look : looks) over_slab.push_back(draw(look, true, true, nullptr));
  // What each fluid adds to the picture is nearest in chromaticity to its own material's colour.
  for (std::size_t m = 0; m < looks.size(); ++m) {
    const glm::dvec3 seen = chromaticity(pictures[m].mean_fluid);
    std::printf("%s: mean colour added %.0f %.0f %.0f; over the slab %d %d %d (bare slab %d %d %d)\n", names[m],
                pictures[m].mean_fluid.r, pictures[m].mean_fluid.g, pictures[m].mean_fluid.b, over_slab[m].centre.r,
                over_slab[m].centre.g, over_slab[m].centre.b, bare.centre.r, bare.centre.g, bare.centre.b);
    std::size_t nearest = 0;
    double best = 1e30;
    for (std::size_t k = 0; k < looks.size(); ++k) {
      const auto& c = looks[k].colour;
      const double d = glm::length(seen - chromaticity(glm::dvec3(c.x, c.y, c.z)));
      if (d < best) best = d, nearest = k;
    }
    EXPECT_EQ(nearest, m) << names[m];
  }
  // Mucus (12 / m) lets the slab show through one particle of fluid: its centre pixel changes
  // with what lies behind it. Milk (3000 / m) hides it: the same pixel over the slab or over
  // nothing.
  const auto behind = [&](std::size_t m) {
    return glm::length(glm::dvec3(over_slab[m].centre - pictures[m].centre));
  };
  std::printf("centre pixel over the slab against over nothing: milk %.1f, mucus %.1f, slime %.1f\n", behind(0),
              behind(1), behind(2));
  EXPECT_GT(behind(1), 60.0);
  EXPECT_LT(behind(0), 10.0);
}

}  // namespace
}  // namespace fluidcast::render
