#pragma once
/// The programs' rendering options (--renderer, --depth-filter, --grid, --pipeline, --marching-cubes,
/// --occlusion-culling, --field-pass, --field, --iso), shared by the viewer and the headless client.

#include <string>

#include <CLI/CLI.hpp>

#include "frame_renderer.hpp"
#include "render/metaball_renderer.hpp"
#include "ui/viewer_model.hpp"

namespace fluidcast::client {

/// What the user asked for on the command line; empty / negative means "the scene's".
struct RenderOptions {
  int grid = 80;
  std::string pipeline = "accelerated";
  std::string marching_cubes = "auto";
  std::string occlusion_culling = "auto";
  bool no_occlusion_culling = false;  // the same as --occlusion-culling off
  std::string field_pass = render::field_pass_name(render::RenderSettings{}.field_pass);
  std::string field;
  float iso_level = -1;
  /// --renderer and the screen-space renderer's --depth-filter.
  std::string renderer = "metaballs";
  std::string depth_filter = "narrow-range";
  [[nodiscard]] SurfaceRenderer surface_renderer() const;
};

/// Adds --grid, --pipeline, --marching-cubes, --occlusion-culling (and --no-occlusion-culling), --field-pass, --field and,
/// with `with_iso`, --iso.
void add_render_options(CLI::App& app, RenderOptions& options, bool with_iso);

/// Applies the options over the settings a scene gave (call after MetaballRenderer::set_scene).
void apply_render_options(const RenderOptions& options, render::RenderSettings& settings);
/// The same for both renderers (after FrameRenderer::set_scene).
void apply_render_options(const RenderOptions& options, FrameRenderer& renderer);

/// The overlay's render widgets as the renderer now stands (the marching-cubes stage in use,
/// automatic resolved).
[[nodiscard]] ui::RenderChoice render_choice(FrameRenderer& renderer);
/// Applies what the widgets (or keys) chose.
void apply_render_choice(const ui::RenderChoice& choice, FrameRenderer& renderer);

}  // namespace fluidcast::client
