#include "frame_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "render/radius_check.hpp"
#include "render/render_util.hpp"

namespace fluidcast::client {

bool parse_surface_renderer(const std::string& name, SurfaceRenderer& out) {
  return render::parse_by_name(
      name, {SurfaceRenderer::metaballs, SurfaceRenderer::screen_space, SurfaceRenderer::automatic},
      surface_renderer_name, out);
}

const char* surface_renderer_name(SurfaceRenderer renderer) {
  switch (renderer) {
    case SurfaceRenderer::metaballs: return "metaballs";
    case SurfaceRenderer::screen_space: return "screen-space";
    case SurfaceRenderer::automatic: return "auto";
  }
  return "?";
}

std::unique_ptr<FrameRenderer> FrameRenderer::create(SurfaceRenderer choice, std::string& error) {
  std::unique_ptr<FrameRenderer> self(new FrameRenderer());
  self->metaballs_ = render::MetaballRenderer::create(error);
  if (!self->metaballs_) return nullptr;
  self->screen_space_ = render::ScreenSpaceRenderer::create(error);
  if (!self->screen_space_) return nullptr;
  self->choice_ = choice;
  self->in_use_ = self->resolve();
  return self;
}

void FrameRenderer::set_scene(const SceneInfoData& scene) {
  scene_ = scene;
  radius_checked_.reset();
  metaballs_->set_scene(scene);
  screen_space_->set_scene(scene);
  chooser_.reset();
}

SurfaceRenderer FrameRenderer::resolve() const {
  if (choice_ != SurfaceRenderer::automatic) return choice_;
  return chooser_.next() == 0 ? SurfaceRenderer::metaballs : SurfaceRenderer::screen_space;
}

void FrameRenderer::hand_over() {
  if (frame_ == nullptr) return;
  const auto start = std::chrono::steady_clock::now();
  update_ms_ = 0;
  if (in_use_ == SurfaceRenderer::metaballs && !metaballs_current_) {
    metaballs_->update(*frame_);
    metaballs_current_ = true;
  } else if (in_use_ == SurfaceRenderer::screen_space && !screen_space_current_) {
    screen_space_->update(*frame_);
    screen_space_current_ = true;
  }
  update_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void FrameRenderer::update(const SharedBuffer& bytes, const wire::Frame& frame) {
  bytes_ = bytes;
  frame_ = &frame;
  metaballs_current_ = screen_space_current_ = false;
  in_use_ = resolve();
  hand_over();
}

void FrameRenderer::set_choice(SurfaceRenderer choice) {
  choice_ = choice;
  in_use_ = resolve();
  hand_over();
}

void FrameRenderer::check_radius(const render::OrbitCamera& camera, int height) {
  const float radius = scene_.particle_radius;
  if (!(radius > 0) || frame_ == nullptr) return;
  const bool metaballs = in_use_ == SurfaceRenderer::metaballs;
  const int grid = std::max(2, metaballs_->settings().grid);
  // Called every draw: compared, not formatted, until something it depends on changes.
  const RadiusChecked key{in_use_, metaballs ? grid : height};
  if (radius_checked_ == key) return;
  radius_checked_ = key;
  if (metaballs) {
    const float cell = metaballs_->grid_spacing();
    const auto check = render::check_metaball_radius(metaballs_->settings().field, metaballs_->settings().iso_level,
                                                     radius, cell);
    if (!check.draws) {
      // --grid takes up to 1024 cells.
      const double needed = std::ceil(static_cast<double>(grid) * check.smallest / radius);
      const std::string finer = needed <= 1024 ? fmt::format(", or raise --grid to {}", needed)
                                               : std::string(" (no --grid up to 1024 is fine enough)");
      spdlog::warn("the scene's ball radius {:.3g} m is too small for the metaball renderer at grid {} (cells of "
                   "{:.3g} m): a lone ball (spray, a drop) can fall between the lattice points and not show, and "
                   "far below that nothing shows; the smallest radius that always draws is {:.3g} m "
                   "(render.particle_radius){}",
                   radius, grid, cell, check.smallest, finer);
    }
  } else {
    const auto check = render::check_screen_space_radius(screen_space_->drawn_radius(1.0f), radius, camera.distance,
                                                         render::OrbitCamera::kFieldOfViewDegrees, height);
    if (!check.draws)
      spdlog::warn("the scene's ball radius {:.3g} m is too small for the screen-space renderer at {} pixels high "
                   "and this view: a sphere is under a pixel across; the smallest radius that draws here is "
                   "{:.3g} m (render.particle_radius), or zoom in",
                   radius, height, check.smallest);
  }
}

void FrameRenderer::draw(const render::OrbitCamera& camera, int width, int height) {
  check_radius(camera, height);
  const auto start = std::chrono::steady_clock::now();
  if (in_use_ == SurfaceRenderer::screen_space)
    screen_space_->draw(camera, width, height);
  else
    metaballs_->draw(camera, width, height);
  // Both draws end with glFinish: the wall time is the frame's cost.
  if (choice_ == SurfaceRenderer::automatic && frame_ != nullptr) {
    const double ms = update_ms_ + std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    chooser_.record(in_use_ == SurfaceRenderer::metaballs ? 0 : 1, ms);
  }
  update_ms_ = 0;  // a redraw of the same frame costs only its draw
}

std::size_t FrameRenderer::triangles() const {
  return in_use_ == SurfaceRenderer::metaballs ? metaballs_->stats().triangles : 0;
}

}  // namespace fluidcast::client
