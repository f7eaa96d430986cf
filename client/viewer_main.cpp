// fluidcast-viewer: a window with the live metaball surface of a fluidcast stream (or of
// synthetic frames). Keys: space pause, +/- iso level, [ ] grid, W wireframe, O orbit, R reset
// camera, S screenshot, H help, Esc quit. Mouse: drag to orbit, scroll to zoom.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/logging.hpp"
#include "frame_source_options.hpp"
#include "render_options.hpp"
#include "gl/debug_output.hpp"
#include "platform/glfw_window.hpp"
#include "render/metaball_renderer.hpp"
#include "render/png_writer.hpp"

namespace {

constexpr const char* kHelp =
    "keys: space pause | +/- iso level | [ ] grid | F field pass (cpu/compute) | M marching cubes (geometry shader/compute "
    "shader/cpu) | W wireframe | O orbit | R reset camera | "
    "S screenshot | left/right seek (replays) | H help | Esc quit; mouse: drag orbit, scroll zoom";

bool save_screenshot(const std::string& path, int width, int height) {
  std::vector<std::uint8_t> bottom_up(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  std::vector<std::uint8_t> top_down(bottom_up.size());
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  for (int y = 0; y < height; ++y) {
    std::copy_n(bottom_up.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(height - 1 - y) * row), row,
                top_down.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y) * row));
  }
  std::string error;
  if (!fluidcast::render::write_png(path, width, height, top_down, error)) {
    spdlog::error("{}", error);
    return false;
  }
  spdlog::info("screenshot written to {}", path);
  return true;
}

}  // namespace

// " | replay 2.3 / 10.0 s (23 %)" for replays, "" otherwise: where the recording stands.
static std::string replay_progress(const fluidcast::SceneInfoData& scene, double sim_time) {
  if (scene.source != fluidcast::wire::Source::Replay || !(scene.end_time > scene.start_time)) return "";
  const double fraction = (sim_time - scene.start_time) / (scene.end_time - scene.start_time);
  return fmt::format(" | replay {:.1f} / {:.1f} s ({:.0f} %) | arrows seek", sim_time, scene.end_time,
                     100.0 * std::clamp(fraction, 0.0, 1.0));
}

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-viewer: draws a fluidcast stream (or synthetic frames) as metaballs "
               "(marching cubes in a geometry or compute shader) in a window."};
  std::string log_level = "info";
  fluidcast::client::FrameSourceOptions source_options;
  fluidcast::client::RenderOptions render_options;
  int frames = 0;
  std::string screenshot = "fluidcast-screenshot.png";
  int width = 960, height = 720;
  fluidcast::app::add_log_level_option(app, log_level);
  fluidcast::client::add_frame_source_options(app, source_options);
  fluidcast::client::add_render_options(app, render_options, /*with_iso=*/false);
  app.add_option("--frames", frames,
                 "Exit after N frames received from the source and drawn, however slow it is (0: run until closed)")
      ->check(CLI::Range(0, 100'000'000));
  app.add_option("--screenshot", screenshot, "PNG written with --frames at exit, and by the S key");
  app.add_option("--width", width, "Window width")->check(CLI::Range(64, 8192));
  app.add_option("--height", height, "Window height")->check(CLI::Range(64, 8192));
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);

  std::string error;
  source_options.client_name = "fluidcast-viewer";
  auto source = fluidcast::client::open_frame_source(source_options, error);
  if (!source) {
    spdlog::error("{}", error);
    return 2;
  }
  auto window = fluidcast::platform::GlfwWindow::create(width, height, "fluidcast", error);
  if (!window) {
    spdlog::error("{}", error);
    return 3;
  }
  if (spdlog::get_level() <= spdlog::level::debug) fluidcast::gl::enable_debug_output();
  spdlog::info("renderer {}; {}", window->renderer_name(), kHelp);
  auto renderer = fluidcast::render::MetaballRenderer::create(error);
  if (!renderer) {
    spdlog::error("{}", error);
    return 3;
  }
  fluidcast::render::OrbitCamera camera;
  fluidcast::SceneInfoData scene;
  bool have_scene = false;
  bool paused = false;
  bool server_paused = false;
  double sim_time = 0;
  bool take_screenshot = false;
  bool refresh = false;
  int screenshot_count = 0;

  fluidcast::platform::WindowCallbacks callbacks;
  callbacks.on_key = [&](int key, int /*mods*/) {
    auto& settings = renderer->settings();
    switch (key) {
      case GLFW_KEY_ESCAPE: window->request_close(); break;
      case GLFW_KEY_SPACE:
        paused = !paused;
        // With a server that allows control the simulation (or replay) pauses for everyone;
        // otherwise only this window stops taking frames.
        server_paused = source->control(paused ? fluidcast::wire::ControlAction::Pause
                                               : fluidcast::wire::ControlAction::Resume) && paused;
        break;
      case GLFW_KEY_LEFT:
      case GLFW_KEY_RIGHT:
        // Replays: seek a second back or forward (the server must allow control).
        if (scene.source == fluidcast::wire::Source::Replay) {
          const double step = key == GLFW_KEY_LEFT ? -1.0 : 1.0;
          const double target = std::clamp(sim_time + step, scene.start_time, scene.end_time);
          if (!source->control(fluidcast::wire::ControlAction::Seek, target))
            spdlog::warn("seeking needs a server started with --allow-control");
          else if (paused || server_paused)
            (void)source->control(fluidcast::wire::ControlAction::Step);
        }
        break;
      case GLFW_KEY_EQUAL:
      case GLFW_KEY_KP_ADD: settings.iso_level *= 1.1f; refresh = true; break;
      case GLFW_KEY_MINUS:
      case GLFW_KEY_KP_SUBTRACT: settings.iso_level /= 1.1f; refresh = true; break;
      case GLFW_KEY_LEFT_BRACKET: settings.grid = std::max(8, settings.grid - 8); refresh = true; break;
      case GLFW_KEY_RIGHT_BRACKET: settings.grid = std::min(512, settings.grid + 8); refresh = true; break;
      case GLFW_KEY_F:
        settings.field_pass = settings.field_pass == fluidcast::render::FieldPass::cpu ? fluidcast::render::FieldPass::compute
                                                                                       : fluidcast::render::FieldPass::cpu;
        spdlog::info("field pass: {}", fluidcast::render::field_pass_name(settings.field_pass));
        refresh = true;
        break;
      case GLFW_KEY_M: {  // geometry -> compute -> cpu -> geometry
        using fluidcast::render::MarchingCubesStage;
        const MarchingCubesStage now = renderer->marching_cubes_stage();
        settings.marching_cubes = now == MarchingCubesStage::geometry_shader  ? MarchingCubesStage::compute_shader
                                  : now == MarchingCubesStage::compute_shader ? MarchingCubesStage::cpu
                                                                              : MarchingCubesStage::geometry_shader;
        spdlog::info("marching cubes stage: {}{}", fluidcast::render::marching_cubes_stage_name(settings.marching_cubes),
                     settings.marching_cubes != MarchingCubesStage::geometry_shader &&
                             settings.field_pass == fluidcast::render::FieldPass::compute
                         ? " (the geometry shader runs while the field pass is compute)"
                         : "");
        refresh = true;
        break;
      }
      case GLFW_KEY_W: settings.wireframe = !settings.wireframe; break;
      case GLFW_KEY_O: camera.orbiting = !camera.orbiting; break;
      case GLFW_KEY_R: camera.reset(); break;
      case GLFW_KEY_S: take_screenshot = true; break;
      case GLFW_KEY_H: spdlog::info("{}", kHelp); break;
      default: break;
    }
  };
  callbacks.on_drag = [&](double dx, double dy) { camera.drag(dx, dy); };
  callbacks.on_scroll = [&](double steps) { camera.zoom(steps); };
  window->set_callbacks(callbacks);

  using clock = std::chrono::steady_clock;
  auto last = clock::now();
  auto title_time = last;
  const auto started = last;
  int rendered = 0, received = 0, frames_since_title = 0;
  std::int64_t latency_ns = 0;
  while (!window->should_close()) {
    window->poll_events();
    // While the server is paused for everyone, frames that come (a step, a seek) are shown.
    if (!paused || server_paused) {
      if (auto input = source->poll(); input && input->frame != nullptr) {
        sim_time = input->frame->sim_time();
        if (!have_scene || !(input->scene == scene)) {
          scene = input->scene;
          renderer->set_scene(scene);
          fluidcast::client::apply_render_options(render_options, renderer->settings());
          const auto& d = scene.domain;
          camera.frame_box({d.min.x, d.min.y, d.min.z}, {d.max.x, d.max.y, d.max.z});
          have_scene = true;
        }
        renderer->update(*input->frame);
        ++received;
        if (input->frame->send_time_ns() > 0) latency_ns = fluidcast::wall_clock_ns() - input->frame->send_time_ns();
      }
    }
    if (refresh) {
      renderer->refresh();
      refresh = false;
    }
    const auto now = clock::now();
    camera.advance(std::chrono::duration<double>(now - last).count());
    last = now;
    int fb_width = 0, fb_height = 0;
    window->framebuffer_size(fb_width, fb_height);  // follows resizes
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    renderer->draw(camera, std::max(1, fb_width), std::max(1, fb_height));
    ++rendered;
    ++frames_since_title;
    // --frames counts what came from the source: a slow server must not end the run (and write
    // the screenshot) on an empty box.
    const bool last_frame = frames > 0 && received >= frames;
    if (take_screenshot || last_frame) {
      std::string path = screenshot;
      if (take_screenshot && !last_frame && screenshot_count > 0) path = fmt::format("{}.{}.png", screenshot, screenshot_count);
      if (!save_screenshot(path, fb_width, fb_height) && last_frame) return 5;
      ++screenshot_count;
      take_screenshot = false;
    }
    window->swap_buffers();
    const double since_title = std::chrono::duration<double>(now - title_time).count();
    if (since_title > 0.5) {
      const auto& s = renderer->stats();
      window->set_title(received == 0
                            ? fmt::format("fluidcast | waiting for the first frame, {:.1f} s | {}",
                                          std::chrono::duration<double>(now - started).count(), source->status())
                            : fmt::format("fluidcast | {:.1f} fps | frame {} | latency {:.1f} ms | {} particles | {} "
                                          "triangles | iso {:.3f} grid {} | {}{}",
                                          frames_since_title / since_title, s.sequence,
                                          static_cast<double>(latency_ns) * 1e-6, s.particles, s.triangles,
                                          renderer->settings().iso_level, renderer->settings().grid, source->status(),
                                          paused ? " | paused" : "") +
                                  replay_progress(scene, sim_time));
      title_time = now;
      frames_since_title = 0;
    }
    if (last_frame) break;
  }
  spdlog::info("viewer drew {} times; {} frames received", rendered, received);
  return 0;
}
