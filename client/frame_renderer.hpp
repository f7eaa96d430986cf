#pragma once
/// The programs' renderer: the metaball pipeline or the screen-space one, chosen by the user
/// (--renderer, the viewer's V key and widget) or per frame (`automatic`: the one whose frames
/// cost less on this device for this scene and view, render::RendererChooser; docs/rendering.md).
/// The frame goes only to the renderer that draws it; a switch hands it the last frame again.

#include <memory>
#include <optional>
#include <string>

#include "protocol/buffer.hpp"
#include "render/metaball_renderer.hpp"
#include "render/renderer_chooser.hpp"
#include "render/screen_space_renderer.hpp"

namespace fluidcast::client {

/// In the order of ui::kRenderers.
enum class SurfaceRenderer { metaballs = 0, screen_space = 1, automatic = 2 };
/// Parses "metaballs", "screen-space" or "auto"; false when unknown.
[[nodiscard]] bool parse_surface_renderer(const std::string& name, SurfaceRenderer& out);
[[nodiscard]] const char* surface_renderer_name(SurfaceRenderer renderer);


class FrameRenderer {
 public:
  /// Builds both renderers' programs; nullptr with `error` on failure.
  [[nodiscard]] static std::unique_ptr<FrameRenderer> create(SurfaceRenderer choice, std::string& error);

  void set_scene(const SceneInfoData& scene);
  /// Keeps the frame (its bytes) and hands it to the renderer that will draw it.
  void update(const SharedBuffer& bytes, const wire::Frame& frame);
  void draw(const render::OrbitCamera& camera, int width, int height);
  void set_choice(SurfaceRenderer choice);
  [[nodiscard]] SurfaceRenderer choice() const { return choice_; }
  /// The renderer that draws the current frame (never automatic).
  [[nodiscard]] SurfaceRenderer in_use() const { return in_use_; }
  [[nodiscard]] render::MetaballRenderer& metaballs() { return *metaballs_; }
  [[nodiscard]] render::ScreenSpaceRenderer& screen_space() { return *screen_space_; }
  /// Triangles of the last metaball frame (0 while screen-space draws).
  [[nodiscard]] std::size_t triangles() const;

 private:
  FrameRenderer() = default;
  [[nodiscard]] SurfaceRenderer resolve() const;
  void hand_over();
  /// Warns (once per scene, renderer, grid and image height) when the scene's ball radius is
  /// too small for the renderer in use to draw every ball, naming the smallest that does.
  void check_radius(const render::OrbitCamera& camera, int height);

  std::unique_ptr<render::MetaballRenderer> metaballs_;
  std::unique_ptr<render::ScreenSpaceRenderer> screen_space_;
  SurfaceRenderer choice_ = SurfaceRenderer::metaballs;
  SurfaceRenderer in_use_ = SurfaceRenderer::metaballs;
  render::RendererChooser chooser_;
  /// Wall time of the current frame's update in the renderer in use (added to its draw).
  double update_ms_ = 0;
  SceneInfoData scene_;
  /// What check_radius last checked for this scene: the renderer, and its grid (metaballs) or
  /// image height (screen-space).
  struct RadiusChecked {
    SurfaceRenderer renderer;
    int size;
    bool operator==(const RadiusChecked&) const = default;
  };
  std::optional<RadiusChecked> radius_checked_;
  SharedBuffer bytes_;
  const wire::Frame* frame_ = nullptr;
  /// Which renderer holds frame_ (the other needs it handed over before it draws).
  bool metaballs_current_ = false, screen_space_current_ = false;
};

}  // namespace fluidcast::client
