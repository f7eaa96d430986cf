#include "render_options.hpp"

#include <algorithm>
#include <iterator>

#include "surface/field_function.hpp"

namespace fluidcast::client {

void add_render_options(CLI::App& app, RenderOptions& options, bool with_iso) {
  app.add_option("--renderer", options.renderer,
                 "metaballs (marching cubes over a grid), screen-space (particles as spheres, depth smoothed on "
                 "screen: no grid, for large particle counts) or auto (per frame the one whose frames cost less "
                 "here, for this scene and view: each tried, the other retried every 60 frames)")
      ->check(CLI::IsMember({"metaballs", "screen-space", "auto"}))->capture_default_str();
  app.add_option("--depth-filter", options.depth_filter,
                 "The screen-space renderer's depth smoothing: narrow-range (Truong & Yuksel 2018), bilateral or none")
      ->check(CLI::IsMember({"narrow-range", "bilateral", "none"}))->capture_default_str();
  app.add_option("--grid", options.grid, "Marching-cubes cells along the domain's longest side")->check(CLI::Range(2, 1024));
  app.add_option("--pipeline", options.pipeline, "accelerated or seed")->check(CLI::IsMember({"accelerated", "seed"}));
  app.add_option("--marching-cubes", options.marching_cubes,
                 "Where the accelerated pipeline runs marching cubes: geometry (shader, every draw), compute (shader, once "
                 "per frame), cpu (threads, once per frame) or auto (cpu on llvmpipe, where it is fastest; geometry "
                 "elsewhere)")
      ->check(CLI::IsMember({"auto", "geometry", "compute", "cpu"}));
  app.add_option("--occlusion-culling", options.occlusion_culling,
                 "With --marching-cubes cpu: on sends the rasteriser only the triangles facing the camera that can "
                 "show at some pixel, off every triangle facing it (the picture is the same), auto culls where the "
                 "frame has at least a quarter of a triangle per pixel, where culling costs less than drawing what it drops")
      ->check(CLI::IsMember({"auto", "on", "off"}))->capture_default_str();
  app.add_flag("--no-occlusion-culling", options.no_occlusion_culling, "The same as --occlusion-culling off");
  app.add_option("--field-pass", options.field_pass, "The accelerated pipeline's field pass: cpu or compute (shaders)")
      ->check(CLI::IsMember({"cpu", "compute"}))->capture_default_str();
  app.add_option("--field", options.field, "compact, inverse_square or inverse_linear (default: the scene's)")
      ->check(CLI::IsMember({"compact", "inverse_square", "inverse_linear"}));
  if (with_iso) app.add_option("--iso", options.iso_level, "Iso level (default: the scene's)");
}

void apply_render_options(const RenderOptions& options, render::RenderSettings& settings) {
  if (!options.field.empty()) (void)surface::parse_field_kind(options.field.c_str(), settings.field.kind);
  if (options.iso_level > 0) settings.iso_level = options.iso_level;
  settings.grid = options.grid;
  (void)render::parse_pipeline(options.pipeline, settings.pipeline);
  (void)render::parse_marching_cubes_stage(options.marching_cubes, settings.marching_cubes);
  (void)render::parse_field_pass(options.field_pass, settings.field_pass);
  (void)render::parse_occlusion_culling(options.occlusion_culling, settings.occlusion_culling);
  if (options.no_occlusion_culling) settings.occlusion_culling = render::OcclusionCulling::off;
}

SurfaceRenderer RenderOptions::surface_renderer() const {
  SurfaceRenderer out = SurfaceRenderer::metaballs;
  (void)parse_surface_renderer(renderer, out);
  return out;
}

void apply_render_options(const RenderOptions& options, FrameRenderer& renderer) {
  apply_render_options(options, renderer.metaballs().settings());
  auto& ss = renderer.screen_space().settings();
  (void)render::parse_depth_filter(options.depth_filter, ss.filter);
  ss.material = renderer.metaballs().settings().material;
  ss.background = renderer.metaballs().settings().background;
}

namespace {
constexpr render::MarchingCubesStage kStages[] = {render::MarchingCubesStage::geometry_shader,
                                                  render::MarchingCubesStage::compute_shader,
                                                  render::MarchingCubesStage::cpu};
static_assert(std::size(kStages) == std::size(ui::kMarchingCubesStages));
}  // namespace

ui::RenderChoice render_choice(FrameRenderer& renderer) {
  const render::RenderSettings& settings = renderer.metaballs().settings();
  const render::MarchingCubesStage stage = renderer.metaballs().marching_cubes_stage();
  ui::RenderChoice choice;
  choice.renderer = static_cast<int>(renderer.choice());
  choice.iso_level = settings.iso_level;
  choice.grid = settings.grid;
  choice.field_pass = settings.field_pass == render::FieldPass::compute ? 1 : 0;
  for (int i = 0; i < static_cast<int>(std::size(kStages)); ++i)
    if (kStages[i] == stage) choice.marching_cubes = i;
  choice.wireframe = settings.wireframe;
  return choice;
}

void apply_render_choice(const ui::RenderChoice& choice, FrameRenderer& renderer) {
  render::RenderSettings& settings = renderer.metaballs().settings();
  const render::RenderSettings before = settings;
  settings.iso_level = choice.iso_level;
  settings.grid = choice.grid;
  settings.field_pass = choice.field_pass == 1 ? render::FieldPass::compute : render::FieldPass::cpu;
  settings.marching_cubes = kStages[std::clamp<std::size_t>(static_cast<std::size_t>(choice.marching_cubes), 0, std::size(kStages) - 1)];
  settings.wireframe = choice.wireframe;
  if (settings.iso_level != before.iso_level || settings.grid != before.grid || settings.field_pass != before.field_pass ||
      settings.marching_cubes != before.marching_cubes)
    renderer.metaballs().refresh();
  static_assert(std::size(ui::kRenderers) == 3);
  renderer.set_choice(static_cast<SurfaceRenderer>(std::clamp(choice.renderer, 0, 2)));
}

}  // namespace fluidcast::client
