// The renderer on a real GL context: the geometry shader's triangles (transform feedback) equal
// the CPU reference and the compute stage's equal the geometry shader's, the seed pipeline agrees
// with the accelerated one, the compute-shader field pass gives the CPU pass's field and surface,
// images are not blank and do not depend on the stage or on culling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "platform/egl_context.hpp"
#include "render/metaball_renderer.hpp"
#include "render/offscreen_target.hpp"
#include "protocol/message_parser.hpp"
#include "render/synthetic_frame_source.hpp"
#include "surface/marching_cubes.hpp"
#include "render/occlusion.hpp"

namespace fluidcast::render {
namespace {

class RendererGl : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    context_ = platform::EglContext::create(error).release();
    ASSERT_NE(context_, nullptr) << error;
    renderer_ = MetaballRenderer::create(error).release();
    ASSERT_NE(renderer_, nullptr) << error;
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete context_;
    renderer_ = nullptr;
    context_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(renderer_, nullptr);
    renderer_->settings() = RenderSettings{};
  }
  static MetaballRenderer& renderer() { return *renderer_; }

  static void load(const FrameInput& input, Pipeline pipeline, int grid,
                   MarchingCubesStage stage = MarchingCubesStage::automatic) {
    load(input, pipeline, grid, FieldPass::cpu, stage);
  }
  static void load(const FrameInput& input, Pipeline pipeline, int grid, FieldPass field_pass,
                   MarchingCubesStage stage = MarchingCubesStage::automatic) {
    ASSERT_NE(input.frame, nullptr);
    renderer().set_scene(input.scene);
    renderer().settings().pipeline = pipeline;
    renderer().settings().field_pass = field_pass;
    renderer().settings().marching_cubes = stage;
    renderer().settings().grid = grid;
    renderer().update(*input.frame);
  }

  /// Triangles of the same frame through the accelerated and the seed pipeline.
  struct PipelineTriangles {
    std::size_t accelerated = 0, seed = 0;
  };
  static PipelineTriangles triangles_in_both_pipelines(const FrameInput& input, int grid) {
    PipelineTriangles out;
    load(input, Pipeline::accelerated, grid);
    out.accelerated = renderer().capture_triangles().size() / 3;
    load(input, Pipeline::seed, grid);
    out.seed = renderer().capture_triangles().size() / 3;
    return out;
  }

  static platform::EglContext* context_;
  static MetaballRenderer* renderer_;
};

using Vertices = std::vector<MetaballRenderer::CapturedVertex>;

/// The reference mesh in the GPU's layout: one vertex per index.
Vertices unindexed(const surface::TriangleMesh& mesh) {
  Vertices out;
  for (const std::uint32_t i : mesh.indices) out.push_back({mesh.vertices[i], mesh.normals[i]});
  return out;
}

/// The largest coordinate difference between corresponding vertices (same count).
struct Deviation {
  double position = 0, normal = 0;
};
Deviation worst_deviation(const Vertices& a, const Vertices& b) {
  Deviation d;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      d.position = std::max(d.position, static_cast<double>(std::abs(a[i].position[c] - b[i].position[c])));
      d.normal = std::max(d.normal, static_cast<double>(std::abs(a[i].normal[c] - b[i].normal[c])));
    }
  }
  return d;
}

platform::EglContext* RendererGl::context_ = nullptr;
MetaballRenderer* RendererGl::renderer_ = nullptr;

TEST_F(RendererGl, GeometryShaderTrianglesEqualTheCpuReference) {
  const SyntheticFrameSource source(40);
  load(source.frame_at(5), Pipeline::accelerated, 48, MarchingCubesStage::geometry_shader);
  const auto captured = renderer().capture_triangles();
  const surface::TriangleMesh reference = surface::extract_isosurface(renderer().lattice(), renderer().settings().iso_level);
  ASSERT_GT(reference.triangle_count(), 1000u);
  ASSERT_EQ(captured.size(), reference.indices.size());
  EXPECT_EQ(renderer().stats().triangles, reference.triangle_count());
  const float box_size = 1.0f;
  const Deviation worst = worst_deviation(captured, unindexed(reference));
  EXPECT_LE(worst.position, 1e-5 * box_size);
  EXPECT_LE(worst.normal, 1e-3);
}

// The compute stage runs the same marching-cubes code into a vertex buffer at offsets from the
// CPU's prefix sum, and the cpu stage the reference's interpolation once per crossed edge: the
// same triangles in the same order as the geometry shader emits.
TEST_F(RendererGl, ComputeAndCpuStageTrianglesEqualTheGeometryShaders) {
  for (const std::uint32_t balls : {40u, 3000u}) {
    const SyntheticFrameSource source(balls);
    const FrameInput input = source.frame_at(9);
    load(input, Pipeline::accelerated, 48, MarchingCubesStage::geometry_shader);
    const auto geometry = renderer().capture_triangles();
    ASSERT_GT(geometry.size(), 3000u) << balls << " balls";
    for (const MarchingCubesStage stage : {MarchingCubesStage::compute_shader, MarchingCubesStage::cpu}) {
      load(input, Pipeline::accelerated, 48, stage);
      ASSERT_EQ(renderer().marching_cubes_stage(), stage);
      const auto mesh = renderer().capture_triangles();
      ASSERT_EQ(mesh.size(), geometry.size()) << balls << " balls, " << marching_cubes_stage_name(stage);
      EXPECT_EQ(mesh.size() / 3, renderer().stats().triangles);
      const Deviation worst = worst_deviation(mesh, geometry);
      EXPECT_LE(worst.position, 1e-6) << balls << " balls, " << marching_cubes_stage_name(stage);
      EXPECT_LE(worst.normal, 1e-5) << balls << " balls, " << marching_cubes_stage_name(stage);
    }
  }
  // Switching the stage without a new frame rebuilds the mesh from the current lattice, and a
  // capture after a culled draw still has every triangle.
  const SyntheticFrameSource source(40);
  load(source.frame_at(2), Pipeline::accelerated, 32, MarchingCubesStage::geometry_shader);
  const std::size_t triangles = renderer().capture_triangles().size();
  renderer().settings().marching_cubes = MarchingCubesStage::compute_shader;
  EXPECT_EQ(renderer().capture_triangles().size(), triangles);
  renderer().settings().marching_cubes = MarchingCubesStage::cpu;
  OffscreenTarget target(64, 48);
  ASSERT_TRUE(target.complete());
  OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  target.bind();
  renderer().draw(camera, 64, 48);
  EXPECT_EQ(renderer().capture_triangles().size(), triangles);
  renderer().settings().marching_cubes = MarchingCubesStage::geometry_shader;
  EXPECT_EQ(renderer().capture_triangles().size(), triangles);
}

TEST_F(RendererGl, AutomaticStageIsCpuOnSoftwareRenderers) {
  const SyntheticFrameSource source(40);
  load(source.frame_at(0), Pipeline::accelerated, 32);
  const bool software = context_->renderer_name().find("llvmpipe") != std::string::npos ||
                        context_->renderer_name().find("softpipe") != std::string::npos;
  EXPECT_EQ(renderer().marching_cubes_stage(), software ? MarchingCubesStage::cpu : MarchingCubesStage::geometry_shader);
  MarchingCubesStage parsed{};
  for (const MarchingCubesStage stage : {MarchingCubesStage::automatic, MarchingCubesStage::geometry_shader,
                                         MarchingCubesStage::compute_shader, MarchingCubesStage::cpu}) {
    ASSERT_TRUE(parse_marching_cubes_stage(marching_cubes_stage_name(stage), parsed));
    EXPECT_EQ(parsed, stage);
  }
  EXPECT_FALSE(parse_marching_cubes_stage("gpu", parsed));
}

TEST_F(RendererGl, SeedAndAcceleratedPipelinesGiveTheSameTriangleCount) {
  const SyntheticFrameSource source(12, 0.08f);
  const FrameInput input = source.frame_at(3);
  const auto [accelerated, seed] = triangles_in_both_pipelines(input, 28);
  ASSERT_GT(accelerated, 200u);
  EXPECT_EQ(seed, accelerated);
}

TEST_F(RendererGl, Q16FramesDrawTheSameSurfaceInBothPipelines) {
  const SyntheticFrameSource source(12, 0.08f, wire::Encoding::Q16);
  const FrameInput input = source.frame_at(7);
  ASSERT_NE(input.frame->particles_q16(), nullptr);
  ASSERT_GT(input.frame->particles_q16()->size(), 0u);
  const auto [accelerated, seed] = triangles_in_both_pipelines(input, 28);
  ASSERT_GT(accelerated, 200u);
  EXPECT_EQ(seed, accelerated);
}

TEST_F(RendererGl, MoreParticlesThanTheTextureWidthAreAllSeen) {
  // 20000 > 16384: the metaball texture wraps into a second row; the seed pipeline must still
  // sum every particle, so it agrees with the CPU field of the accelerated pipeline.
  const SyntheticFrameSource source(20000, 0.03f);
  const FrameInput input = source.frame_at(1);
  const auto [accelerated, seed] = triangles_in_both_pipelines(input, 6);
  ASSERT_GT(accelerated, 0u);
  EXPECT_EQ(seed, accelerated);
}

// `count` balls of radius 0.01..0.06 in and around the unit domain: a quarter centred exactly on
// points of the grid of spacing 1/grid, some of those on the domain's faces (the lattice's
// boundary), some centres outside the domain (their supports reach in), the rest anywhere.
FrameInput random_balls(std::uint32_t count, std::uint32_t seed, int grid) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> anywhere(-0.05f, 1.05f), radius(0.01f, 0.06f);
  std::uniform_int_distribution<int> lattice_index(0, grid);
  const float h = 1.0f / static_cast<float>(grid);
  std::vector<wire::Particle> particles;
  for (std::uint32_t n = 0; n < count; ++n) {
    std::array<float, 3> c{anywhere(random), anywhere(random), anywhere(random)};
    if (n % 4 == 0) {
      for (float& x : c) x = static_cast<float>(lattice_index(random)) * h;
    }
    if (n % 8 == 0) c[n % 3] = (n / 8) % 2 == 0 ? 0.0f : 1.0f;
    particles.emplace_back(c[0], c[1], c[2], radius(random));
  }
  FrameInput input;
  input.scene.particle_count = count;
  input.bytes = encode_frame(FrameHeader{seed, 0.0, 0}, particles);
  if (verify_message(input.bytes->bytes(), ParserLimits{kMaxServerMessageBytes, 64, 1u << 20}).status == ParseStatus::good) {
    input.frame = message_root(input.bytes->bytes())->payload_as_Frame();
  }
  return input;
}

// The bound: |gpu - cpu| <= 1e-6 max(|cpu|, 1) for values, 1 being the field's scale (a
// compact ball is 1 at its centre; the iso levels are 0.2..0.8). Both passes add the same terms in
// the same order with the same float operations, so on an IEEE device they agree bit for bit; a
// GPU whose division or square root is off by a few ulps moves each term by ~1e-7 of itself, and
// the terms are all positive, so the sum stays within a few 1e-7 of the scale. A gradient is a
// difference of two such values over a run >= h, so it may move by 2e-6 of the local value scale
// over h: |gpu - cpu| <= 1e-6 max(|g_cpu|, 2 max(1, |v| at the point and its 6 neighbours) / h).
TEST_F(RendererGl, ComputeFieldEqualsTheCpuFieldAtEveryLatticePoint) {
  const int grid = 40;
  const FrameInput input = random_balls(300, 7, grid);
  ASSERT_NE(input.frame, nullptr);
  for (surface::FieldKind kind :
       {surface::FieldKind::compact, surface::FieldKind::inverse_square, surface::FieldKind::inverse_linear}) {
    SCOPED_TRACE(surface::field_kind_name(kind));
    renderer().set_scene(input.scene);
    renderer().settings().field.kind = kind;
    renderer().settings().grid = grid;
    renderer().settings().field_pass = FieldPass::cpu;
    renderer().update(*input.frame);
    const surface::LatticeGeometry geometry = renderer().field_geometry();
    const std::vector<float> cpu = renderer().read_field_texels();
    const std::vector<std::uint32_t> cpu_cells = renderer().read_active_cells();
    renderer().settings().field_pass = FieldPass::compute;
    renderer().refresh();
    const std::vector<float> gpu = renderer().read_field_texels();
    ASSERT_EQ(renderer().field_geometry().points, geometry.points);
    ASSERT_EQ(renderer().field_geometry().origin, geometry.origin);
    ASSERT_EQ(renderer().field_geometry().spacing, geometry.spacing);
    ASSERT_EQ(gpu.size(), cpu.size());
    const auto p = geometry.points;
    ASSERT_GT(p[0] * p[1] * p[2], 30 * 30 * 30);  // the balls outside widen it to the whole domain
    const auto at = [&](int i, int j, int k) {
      return 4 * (static_cast<std::size_t>(i) +
                  static_cast<std::size_t>(p[0]) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(p[1]) * static_cast<std::size_t>(k)));
    };
    std::size_t value_failures = 0, gradient_failures = 0, inside = 0;
    double worst_value = 0, worst_gradient = 0;
    for (int k = 0; k < p[2]; ++k) {
      for (int j = 0; j < p[1]; ++j) {
        for (int i = 0; i < p[0]; ++i) {
          const std::size_t t = at(i, j, k);
          const double v = cpu[t];
          inside += v >= renderer().settings().iso_level ? 1 : 0;
          const double value_error = std::abs(static_cast<double>(gpu[t]) - v);
          worst_value = std::max(worst_value, value_error / std::max(std::abs(v), 1.0));
          value_failures += value_error <= 1e-6 * std::max(std::abs(v), 1.0) ? 0 : 1;
          double local = std::max(1.0, std::abs(v));
          for (int a = 0; a < 3; ++a) {
            for (int step : {-1, 1}) {
              std::array<int, 3> q{i, j, k};
              q[static_cast<std::size_t>(a)] = std::clamp(q[static_cast<std::size_t>(a)] + step, 0, p[static_cast<std::size_t>(a)] - 1);
              local = std::max(local, static_cast<double>(std::abs(cpu[at(q[0], q[1], q[2])])));
            }
          }
          for (std::size_t c = 1; c < 4; ++c) {
            const double g = cpu[t + c];
            const double scale = std::max(std::abs(g), 2.0 * local / static_cast<double>(geometry.spacing));
            const double error = std::abs(static_cast<double>(gpu[t + c]) - g);
            worst_gradient = std::max(worst_gradient, error / scale);
            gradient_failures += error <= 1e-6 * scale ? 0 : 1;
          }
        }
      }
    }
    EXPECT_GT(inside, 1000u);  // the field crosses the iso level: a real surface
    EXPECT_EQ(value_failures, 0u) << "worst relative value error " << worst_value;
    EXPECT_EQ(gradient_failures, 0u) << "worst relative gradient error " << worst_gradient;
    char worst[96];
    std::snprintf(worst, sizeof worst, "value %.3g, gradient %.3g (relative to the bounds' scales)", worst_value, worst_gradient);
    RecordProperty(std::string("worst_error_") + surface::field_kind_name(kind), worst);
    // The GPU's compaction lists the same cells in the same (ascending) order.
    EXPECT_EQ(renderer().read_active_cells(), cpu_cells);
    EXPECT_EQ(renderer().stats().active_cells, cpu_cells.size());
  }
}

TEST_F(RendererGl, ComputeFieldPassTrianglesEqualTheCpuReference) {
  const SyntheticFrameSource source(40);
  const FrameInput input = source.frame_at(5);
  load(input, Pipeline::accelerated, 48, FieldPass::cpu);
  const surface::FieldLattice lattice = renderer().lattice();
  const surface::TriangleMesh reference = surface::extract_isosurface(lattice, renderer().settings().iso_level);
  ASSERT_GT(reference.triangle_count(), 1000u);
  load(input, Pipeline::accelerated, 48, FieldPass::compute);
  EXPECT_TRUE(renderer().lattice().empty());  // the CPU never held this field
  const auto captured = renderer().capture_triangles();
  ASSERT_EQ(captured.size(), reference.indices.size());
  EXPECT_EQ(renderer().stats().triangles, reference.triangle_count());
  const Deviation worst = worst_deviation(captured, unindexed(reference));
  EXPECT_LE(worst.position, 1e-5);  // the unit box
  EXPECT_LE(worst.normal, 1e-3);
  // A frame without balls (no lattice at all) draws nothing; one tiny ball as many cells as the CPU.
  const SyntheticFrameSource empty(0);
  load(empty.frame_at(0), Pipeline::accelerated, 40, FieldPass::compute);
  EXPECT_TRUE(renderer().field_geometry().empty());
  EXPECT_EQ(renderer().stats().active_cells, 0u);
  EXPECT_EQ(renderer().stats().triangles, 0u);
  EXPECT_TRUE(renderer().capture_triangles().empty());
  const SyntheticFrameSource tiny(1, 0.0005f);
  load(tiny.frame_at(0), Pipeline::accelerated, 40, FieldPass::cpu);
  const FrameStats cpu = renderer().stats();
  load(tiny.frame_at(0), Pipeline::accelerated, 40, FieldPass::compute);
  EXPECT_EQ(renderer().stats().active_cells, cpu.active_cells);
  EXPECT_EQ(renderer().stats().triangles, cpu.triangles);
  EXPECT_EQ(renderer().capture_triangles().size(), 3 * cpu.triangles);
}

TEST_F(RendererGl, ComputeFieldPassDrawsTheSameImage) {
  SyntheticFrameSource source(100);
  OffscreenTarget target(320, 240);
  ASSERT_TRUE(target.complete());
  OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  const FrameInput input = source.frame_at(30);
  // Both through the geometry shader (the compute stage needs the CPU pass): only the field differs.
  load(input, Pipeline::accelerated, 40, FieldPass::cpu, MarchingCubesStage::geometry_shader);
  target.bind();
  renderer().draw(camera, 320, 240);
  const auto cpu = target.read_rgba();
  load(input, Pipeline::accelerated, 40, FieldPass::compute, MarchingCubesStage::geometry_shader);
  target.bind();
  renderer().draw(camera, 320, 240);
  EXPECT_EQ(target.read_rgba(), cpu);
}

double fluid_coverage(const std::vector<std::uint8_t>& rgba) {
  std::size_t fluid = 0;
  for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
    // The material is blue; the background is near black and the box outline grey.
    if (rgba[i + 2] > 60 && rgba[i + 2] > rgba[i] + 30) ++fluid;
  }
  return static_cast<double>(fluid) / static_cast<double>(rgba.size() / 4);
}

TEST_F(RendererGl, ImagesShowTheFluidAndChangeBetweenFrames) {
  SyntheticFrameSource source(100);
  OffscreenTarget target(320, 240);
  ASSERT_TRUE(target.complete());
  OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  const FrameInput first = source.frame_at(0);
  load(first, Pipeline::accelerated, 40);
  target.bind();
  renderer().draw(camera, 320, 240);
  const auto image0 = target.read_rgba();
  load(source.frame_at(60), Pipeline::accelerated, 40);
  target.bind();
  renderer().draw(camera, 320, 240);
  const auto image1 = target.read_rgba();
  // 100 balls at 10 % volume fraction seen through a unit box filling ~40 % of the image.
  const double c0 = fluid_coverage(image0);
  EXPECT_GT(c0, 0.10);
  EXPECT_LT(c0, 0.60);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < image0.size(); ++i) changed += image0[i] != image1[i] ? 1 : 0;
  EXPECT_GT(changed, image0.size() / 50);
  // An empty frame shows no fluid at all.
  const SyntheticFrameSource none(1, 0.0005f);
  load(none.frame_at(0), Pipeline::accelerated, 40);
  target.bind();
  renderer().draw(camera, 320, 240);
  EXPECT_LT(fluid_coverage(target.read_rgba()), 0.001);
}

// The same surface drawn four ways gives the same picture: the accelerated pipeline culls back
// faces (its surface is closed and counter-clockwise from outside), with marching cubes in the
// geometry shader, in the compute shader or on the CPU (which writes only the triangles facing
// the camera); the seed pipeline draws every face. A wrong winding would cull the near side and
// show the far one; a wrong vertex layout would scramble it; culling for the wrong eye would leave
// holes.
TEST_F(RendererGl, ImagesAgreeAcrossStagesAndWithTheUnculledSeedPipeline) {
  const SyntheticFrameSource source(25, 0.09f);
  const FrameInput input = source.frame_at(4);
  OffscreenTarget target(200, 150);
  ASSERT_TRUE(target.complete());
  OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  const auto render = [&](Pipeline pipeline, MarchingCubesStage stage) {
    load(input, pipeline, 32, stage);
    target.bind();
    renderer().draw(camera, 200, 150);
    return target.read_rgba();
  };
  const auto seed = render(Pipeline::seed, MarchingCubesStage::automatic);
  const auto geometry = render(Pipeline::accelerated, MarchingCubesStage::geometry_shader);
  const auto compute = render(Pipeline::accelerated, MarchingCubesStage::compute_shader);
  const auto cpu = render(Pipeline::accelerated, MarchingCubesStage::cpu);
  ASSERT_GT(fluid_coverage(seed), 0.05);
  const auto differing_pixels = [](const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    std::size_t count = 0;
    for (std::size_t i = 0; i + 3 < a.size(); i += 4) {
      int worst = 0;
      for (std::size_t c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(a[i + c]) - int(b[i + c])));
      count += worst > 8 ? 1 : 0;
    }
    return static_cast<double>(count) / static_cast<double>(a.size() / 4);
  };
  EXPECT_LT(differing_pixels(geometry, compute), 0.001);
  EXPECT_LT(differing_pixels(geometry, cpu), 0.001);
  // The seed pipeline sums its field in the geometry shader in another order, so silhouettes move
  // by a pixel here and there (0.4 %); the wrong winding differs on 14 % of the pixels.
  EXPECT_LT(differing_pixels(seed, geometry), 0.01);
}

// Occlusion culling leaves out only what no pixel shows: the same image with and without it, from
// outside at several angles (each plane and row order) and from inside the box, while a dense
// scene sends far fewer triangles to the rasteriser.
TEST_F(RendererGl, OcclusionCullingDrawsTheSameImageWithFewerTriangles) {
  const SyntheticFrameSource source(3000, 0.03f);
  const FrameInput input = source.frame_at(2);
  OffscreenTarget target(320, 240);
  ASSERT_TRUE(target.complete());
  load(input, Pipeline::accelerated, 64, MarchingCubesStage::cpu);
  OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  camera.orbiting = false;
  const auto render = [&](bool culling) {
    renderer().settings().occlusion_culling = culling ? OcclusionCulling::on : OcclusionCulling::off;
    target.bind();
    renderer().draw(camera, 320, 240);
    return target.read_rgba();
  };
  struct View {
    float azimuth, elevation, distance_scale;
  };
  for (const View v : {View{0.6f, 0.45f, 1.0f}, View{2.4f, -0.7f, 1.0f}, View{4.0f, 0.9f, 1.0f}, View{5.5f, -0.2f, 1.0f},
                       View{1.2f, 0.3f, 0.1f}}) {
    camera.reset();
    camera.azimuth = v.azimuth;
    camera.elevation = v.elevation;
    camera.distance *= v.distance_scale;
    const auto all = render(false);
    const std::size_t facing = renderer().stats().drawn_triangles;
    const auto culled = render(true);
    const std::size_t kept = renderer().stats().drawn_triangles;
    // Seen from below the lit side is away, so count what is not background (the corner pixel).
    std::size_t drawn = 0;
    for (std::size_t i = 0; i + 3 < all.size(); i += 4) drawn += std::equal(&all[i], &all[i + 3], &all[0]) ? 0 : 1;
    ASSERT_GT(drawn, all.size() / 4 / 10) << "azimuth " << v.azimuth;
    std::size_t differing = 0;
    for (std::size_t i = 0; i < all.size(); ++i) differing += all[i] != culled[i] ? 1 : 0;
    EXPECT_EQ(differing, 0u) << "azimuth " << v.azimuth << ", distance x" << v.distance_scale;
    EXPECT_LT(kept, facing) << "azimuth " << v.azimuth;
    if (v.distance_scale == 1.0f) {
      EXPECT_LT(kept, facing / 2) << "a dense scene from outside";
    }
  }
}

// The culler's edge margins assume that it puts a point in window coordinates within
// kProjectionRoundingPerPixel (per pixel of the viewport's larger side) of where the GL does, on
// top of llvmpipe's 1/512 px vertex snapping (which the image test above checks). Measured here
// against the GL's own clip coordinates (transform feedback of a vertex shader's gl_Position,
// as the mesh program computes it) for points all over the box, from several views at two
// viewport sizes, mapped to the window in double precision: the culler's difference stays under
// half its allowance, leaving the other half for the GL's own float viewport transform (a unit or
// two in the last place of the window coordinate).
TEST_F(RendererGl, OcclusionCullersProjectionAgreesWithTheGls) {
  constexpr std::string_view kProject =
      "layout(location = 0) in vec3 position;\n"
      "uniform mat4 view_projection;\n"
      "void main() { gl_Position = view_projection * vec4(position, 1.0); }\n";
  auto built = gl::Program::build({gl::ShaderStage{GL_VERTEX_SHADER, "project.vert", {"#version 450 core\n", kProject}}},
                                  {"gl_Position"});
  ASSERT_TRUE(built.program) << built.error;
  const gl::Program& program = *built.program;
  std::mt19937 random(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> points;
  for (int n = 0; n < 30000; ++n) {
    for (int c = 0; c < 3; ++c) points.push_back(unit(random));
  }
  const auto count = static_cast<GLsizei>(points.size() / 3);
  gl::Buffer input, output;
  glNamedBufferStorage(input.name(), static_cast<GLsizeiptr>(points.size() * sizeof(float)), points.data(), 0);
  glNamedBufferStorage(output.name(), static_cast<GLsizeiptr>(4 * count * sizeof(float)), nullptr, GL_MAP_READ_BIT);
  gl::VertexArray vao;
  glVertexArrayVertexBuffer(vao.name(), 0, input.name(), 0, 3 * sizeof(float));
  glVertexArrayAttribFormat(vao.name(), 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao.name(), 0, 0);
  glEnableVertexArrayAttrib(vao.name(), 0);
  OffscreenTarget target(1, 1);  // a draw needs a complete framebuffer (surfaceless EGL has none)
  ASSERT_TRUE(target.complete());
  target.bind();
  OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  struct Viewport {
    int width, height;
  };
  for (const Viewport size : {Viewport{640, 480}, Viewport{1920, 1080}}) {
    double worst = 0;
    std::size_t compared = 0;
    for (const float azimuth : {0.6f, 2.4f, 4.0f, 5.5f}) {
      camera.reset();
      camera.azimuth = azimuth;
      const glm::mat4 view_projection =
          camera.projection(static_cast<float>(size.width) / static_cast<float>(size.height)) * camera.view();
      program.use();
      glUniformMatrix4fv(program.uniform("view_projection"), 1, GL_FALSE, &view_projection[0][0]);
      glBindVertexArray(vao.name());
      glEnable(GL_RASTERIZER_DISCARD);
      glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, output.name());
      glBeginTransformFeedback(GL_POINTS);
      glDrawArrays(GL_POINTS, 0, count);
      glEndTransformFeedback();
      glDisable(GL_RASTERIZER_DISCARD);
      glBindVertexArray(0);
      std::vector<float> clip(4 * static_cast<std::size_t>(count));
      glGetNamedBufferSubData(output.name(), 0, static_cast<GLsizeiptr>(clip.size() * sizeof(float)), clip.data());
      surface::PixelView view;
      std::copy_n(&view_projection[0][0], 16, view.view_projection.begin());
      view.width = size.width;
      view.height = size.height;
      surface::OcclusionCuller culler;
      culler.begin(view, surface::LatticeGeometry{{0, 0, 0}, 1.0f / 64, {65, 65, 65}});
      for (std::size_t p = 0; p < static_cast<std::size_t>(count); ++p) {
        float x = 0, y = 0;
        if (!culler.window_position(&points[3 * p], x, y)) continue;
        const double w = clip[4 * p + 3];
        ASSERT_GT(w, 0.0) << "point " << p << ": transform feedback captured no gl_Position";
        const double gl_x = (clip[4 * p] / w + 1.0) * 0.5 * size.width;
        const double gl_y = (clip[4 * p + 1] / w + 1.0) * 0.5 * size.height;
        worst = std::max({worst, std::abs(x - gl_x), std::abs(y - gl_y)});
        ++compared;
      }
    }
    ASSERT_GT(compared, 100000u);
    const double allowance = static_cast<double>(surface::OcclusionCuller::kProjectionRoundingPerPixel) * std::max(size.width, size.height);
    std::printf("  %dx%d: the culler's window coordinates within %.2g px of the GL's (allowance %.2g px)\n", size.width,
                size.height, worst, allowance);
    EXPECT_LT(worst, 0.5 * allowance) << size.width << "x" << size.height;
  }
}

// By default the cpu stage culls a frame of many small triangles (the dense scene above) and sends
// a frame of few large ones whole, each as culling on or off would, with the same image.
TEST_F(RendererGl, AutomaticOcclusionCullingTakesOnlyFramesWithManyTrianglesPerPixel) {
  OffscreenTarget target(320, 240);
  ASSERT_TRUE(target.complete());
  const double pixels = 320.0 * 240.0;
  ASSERT_EQ(RenderSettings{}.occlusion_culling, OcclusionCulling::automatic) << "the default";
  OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  camera.orbiting = false;
  const auto render = [&](OcclusionCulling culling) {
    renderer().settings().occlusion_culling = culling;
    target.bind();
    renderer().draw(camera, 320, 240);
    return target.read_rgba();
  };
  struct Case {
    std::uint32_t balls;
    float radius;
    int grid;
    bool dense;
  };
  for (const Case c : {Case{3000, 0.03f, 64, true}, Case{20, 0.12f, 32, false}}) {
    load(SyntheticFrameSource(c.balls, c.radius).frame_at(2), Pipeline::accelerated, c.grid, MarchingCubesStage::cpu);
    const auto chosen = render(OcclusionCulling::automatic);
    const bool culled = renderer().stats().occlusion_culled;
    const std::size_t drawn = renderer().stats().drawn_triangles;
    const std::size_t triangles = renderer().stats().triangles;
    ASSERT_EQ(static_cast<double>(triangles) >= kAutoCullTrianglesPerPixel * pixels, c.dense) << c.balls << " balls";
    EXPECT_EQ(culled, c.dense) << c.balls << " balls";
    const auto same = render(c.dense ? OcclusionCulling::on : OcclusionCulling::off);
    EXPECT_EQ(renderer().stats().occlusion_culled, c.dense);
    EXPECT_TRUE(chosen == same) << c.balls << " balls: the image differs";
    if (!c.dense) {
      EXPECT_EQ(drawn, renderer().stats().drawn_triangles) << "every facing triangle";
    }
  }
}

}  // namespace
}  // namespace fluidcast::render
