// fluidcast-viewer: a window with the live metaball surface of a fluidcast stream (or of
// synthetic frames), with an on-screen status panel, controls, a timeline for replays and a help
// panel (ui::Overlay over a ui::ViewerModel). Keys: ui::kKeys (H shows them).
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
#include "app/stop_signal.hpp"
#include "frame_renderer.hpp"
#include "frame_source_options.hpp"
#include "render_options.hpp"
#include "gl/debug_output.hpp"
#include "platform/glfw_window.hpp"
#include "render/metaball_renderer.hpp"
#include "render/png_writer.hpp"
#include "ui/overlay.hpp"
#include "ui/viewer_model.hpp"

namespace {

// "space: pause / resume ... | H: this help", for the log.
std::string key_help() {
  std::string line;
  for (const auto& [key, what] : fluidcast::ui::kKeys) line += fmt::format("{}{}: {}", line.empty() ? "" : " | ", key, what);
  return line;
}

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

int main(int argc, char** argv) try {
  CLI::App app{"fluidcast-viewer: draws a fluidcast stream, a recording or synthetic frames in a window, with "
               "either renderer (--renderer): metaballs (marching cubes in a geometry or compute shader, or on "
               "the CPU) or screen-space (particle depth and thickness, smoothed and shaded)."};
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
                 "Exit after N frames received from the source and drawn, however slow it is, or when a replay "
                 "ends before that (0: run until closed)")
      ->check(CLI::Range(0, 100'000'000));
  app.add_option("--screenshot", screenshot, "PNG written with --frames at exit, and by the S key");
  app.add_option("--width", width, "Window width")->check(CLI::Range(64, 8192));
  app.add_option("--height", height, "Window height")->check(CLI::Range(64, 8192));
  bool no_overlay = false, start_hidden = false;
  app.add_flag("--no-overlay", no_overlay, "No on-screen status and controls (the title bar still shows the status)");
  app.add_flag("--hide-overlay", start_hidden, "Start with the overlay hidden (U shows it)");
  app.footer("Exit status: 0 closed; 2 bad options or files; 3 no window or GL; 4 the frame source failed (a "
             "recording that cannot be read, the network); 5 a screenshot could not be written.");
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);

  std::string error;
  source_options.client_name = "fluidcast-viewer";
  source_options.paced_replay = true;  // a recording plays at its own pace, with the timeline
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
  spdlog::info("renderer {}; keys: {}", window->renderer_name(), key_help());
  auto renderer = fluidcast::client::FrameRenderer::create(render_options.surface_renderer(), error);
  if (!renderer) {
    spdlog::error("{}", error);
    return 3;
  }
  std::unique_ptr<fluidcast::ui::Overlay> overlay;
  if (!no_overlay) {
    overlay = fluidcast::ui::Overlay::create(window->native_handle(), error);
    if (!overlay) spdlog::warn("{}; the viewer runs without its overlay", error);
  }
  using clock = std::chrono::steady_clock;
  const auto started = clock::now();
  const auto seconds_now = [&] { return std::chrono::duration<double>(clock::now() - started).count(); };
  fluidcast::ui::ViewerModel model(
      [&](fluidcast::wire::ControlAction action, double value) { return source->control(action, value); },
      seconds_now());
  model.set_renderer_name(window->renderer_name());
  if (start_hidden) model.toggle_overlay();
  fluidcast::render::OrbitCamera camera;
  bool take_screenshot = false;
  int screenshot_count = 0;

  fluidcast::platform::WindowCallbacks callbacks;
  callbacks.on_key = [&](int key, int /*mods*/) {
    if (overlay && overlay->wants_keyboard()) return;
    auto& r = model.render_choice();
    switch (key) {
      case GLFW_KEY_ESCAPE: window->request_close(); break;
      // With a server that allows control the simulation (or replay) pauses for everyone;
      // otherwise only this window stops taking frames.
      case GLFW_KEY_SPACE: model.toggle_pause(); break;
      case GLFW_KEY_N: model.step(); break;
      case GLFW_KEY_LEFT:
      case GLFW_KEY_RIGHT:
        if (!model.is_replay()) break;
        if (!model.timeline_enabled()) spdlog::warn("seeking needs a server started with --allow-control");
        model.seek_by(key == GLFW_KEY_LEFT ? -1.0 : 1.0);
        break;
      case GLFW_KEY_EQUAL:
      case GLFW_KEY_KP_ADD: r.iso_level *= 1.1f; break;
      case GLFW_KEY_MINUS:
      case GLFW_KEY_KP_SUBTRACT: r.iso_level /= 1.1f; break;
      case GLFW_KEY_LEFT_BRACKET: r.grid = std::max(fluidcast::ui::kMinGrid, r.grid - 8); break;
      case GLFW_KEY_RIGHT_BRACKET: r.grid = std::min(fluidcast::ui::kMaxGrid, r.grid + 8); break;
      case GLFW_KEY_F: r.field_pass = 1 - r.field_pass; break;
      case GLFW_KEY_V: r.renderer = (r.renderer + 1) % 3; break;  // metaballs -> screen-space -> auto
      case GLFW_KEY_M: r.marching_cubes = (r.marching_cubes + 1) % 3; break;  // geometry -> compute -> cpu
      case GLFW_KEY_W: r.wireframe = !r.wireframe; break;
      case GLFW_KEY_O: camera.orbiting = !camera.orbiting; break;
      case GLFW_KEY_R: camera.reset(); break;
      case GLFW_KEY_S: take_screenshot = true; break;
      case GLFW_KEY_U: model.toggle_overlay(); break;
      case GLFW_KEY_H:
        model.toggle_help();
        if (!overlay) spdlog::info("{}", key_help());
        break;
      default: break;
    }
  };
  // Mouse over a panel works the panel, not the camera.
  callbacks.on_drag = [&](double dx, double dy) {
    if (!overlay || !overlay->wants_mouse()) camera.drag(dx, dy);
  };
  callbacks.on_scroll = [&](double steps) {
    if (!overlay || !overlay->wants_mouse()) camera.zoom(steps);
  };
  window->set_callbacks(callbacks);

  auto last = clock::now();
  auto title_time = last;
  int rendered = 0, received = 0;
  double last_report = -1;
  fluidcast::app::install_stop_signals();
  while (!window->should_close()) {
    if (const int sig = fluidcast::app::stop_signal(); sig != 0) {
      spdlog::info("stopping on signal {} after {} frames", sig, received);
      break;
    }
    window->poll_events();
    const double now_s = seconds_now();
    if (now_s - last_report >= 0.1) {
      model.on_report(source->report());
      last_report = now_s;
    }
    // While the server is paused for everyone, frames that come (a step, a seek) are shown.
    if (model.takes_frames()) {
      if (auto input = source->poll(); input && input->frame != nullptr) {
        if (!model.have_scene() || !(input->scene == model.scene())) {
          renderer->set_scene(input->scene);
          fluidcast::client::apply_render_options(render_options, *renderer);
          model.set_render_choice(fluidcast::client::render_choice(*renderer));
          const auto& d = input->scene.domain;
          camera.frame_box({d.min.x, d.min.y, d.min.z}, {d.max.x, d.max.y, d.max.z});
          model.on_scene(input->scene);
        }
        renderer->update(input->bytes, *input->frame);
        ++received;
        model.on_frame(input->frame->sim_time(), input->frame->sequence(), fluidcast::particle_count(*input->frame));
      }
    }
    if (fluidcast::ui::RenderChoice choice; model.take_render_change(choice)) {
      auto& metaballs = renderer->metaballs();
      const auto before = metaballs.settings().marching_cubes;
      const auto renderer_before = renderer->choice();
      fluidcast::client::apply_render_choice(choice, *renderer);
      if (metaballs.settings().marching_cubes != before)
        spdlog::info("marching cubes stage: {}{}",
                     fluidcast::render::marching_cubes_stage_name(metaballs.settings().marching_cubes),
                     metaballs.marching_cubes_stage() != metaballs.settings().marching_cubes
                         ? " (the geometry shader runs while the field pass is compute)"
                         : "");
      if (renderer->choice() != renderer_before)
        spdlog::info("renderer: {}", fluidcast::client::surface_renderer_name(renderer->choice()));
    }
    const auto now = clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    camera.advance(dt);
    last = now;
    int fb_width = 0, fb_height = 0;
    window->framebuffer_size(fb_width, fb_height);  // follows resizes
    fb_width = std::max(1, fb_width);
    fb_height = std::max(1, fb_height);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    renderer->draw(camera, fb_width, fb_height);
    if (overlay) overlay->draw(model, fb_width, fb_height, now_s, dt);
    model.on_draw(renderer->triangles(), now_s);
    ++rendered;
    // --frames counts what came from the source: a slow server must not end the run (and write
    // the screenshot) on an empty box.
    // A replay that ended (paused on its last frame) before N frames came ends the run too.
    const bool source_ended = frames > 0 && received > 0 && !source->alive();
    if (source_ended && received < frames)
      spdlog::warn("the source ended after {} of the {} frames asked for", received, frames);
    const bool last_frame = frames > 0 && (received >= frames || source_ended);
    if (take_screenshot || last_frame) {
      std::string path = screenshot;
      if (take_screenshot && !last_frame && screenshot_count > 0) path = fmt::format("{}.{}.png", screenshot, screenshot_count);
      if (!save_screenshot(path, fb_width, fb_height) && last_frame) return 5;
      ++screenshot_count;
      take_screenshot = false;
    }
    window->swap_buffers();
    if (std::chrono::duration<double>(now - title_time).count() > 0.5) {
      window->set_title("fluidcast | " + model.summary(now_s));
      title_time = now;
    }
    if (last_frame) break;
  }
  spdlog::info("viewer drew {} times; {} frames received", rendered, received);
  if (!fluidcast::client::all_frames_readable(source->report(), source_options)) return 4;
  return 0;
} catch (const std::exception& e) {
  // Whatever the recording reader, the network or GL raised that nothing above handled: a clear
  // message and exit status 4 (the frame source failed), never an abort.
  spdlog::error("fluidcast-viewer: {}", e.what());
  return 4;
}
