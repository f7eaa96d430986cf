// fluidcast-headless: renders received (or synthetic) frames off-screen through EGL and writes
// PNGs, per-frame stats as JSON lines and, on request, the emitted triangles as PLY.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <thread>
#include <filesystem>
#include <optional>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "app/logging.hpp"
#include "app/stop_signal.hpp"
#include "frame_renderer.hpp"
#include "frame_source_options.hpp"
#include "render_options.hpp"
#include "gl/debug_output.hpp"
#include "platform/egl_context.hpp"
#include "render/metaball_renderer.hpp"
#include "render/offscreen_target.hpp"
#include "render/png_writer.hpp"
#include "ui/overlay.hpp"
#include "ui/viewer_model.hpp"

namespace {

using fluidcast::render::MetaballRenderer;

bool write_ply(const std::string& path, const std::vector<MetaballRenderer::CapturedVertex>& vertices) {
  std::ofstream out(path);
  if (!out) return false;
  out << "ply\nformat ascii 1.0\nelement vertex " << vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
         "property float nz\nelement face "
      << vertices.size() / 3 << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : vertices) {
    out << v.position[0] << ' ' << v.position[1] << ' ' << v.position[2] << ' ' << v.normal[0] << ' ' << v.normal[1]
        << ' ' << v.normal[2] << '\n';
  }
  for (std::size_t i = 0; i + 2 < vertices.size(); i += 3) out << "3 " << i << ' ' << i + 1 << ' ' << i + 2 << '\n';
  return static_cast<bool>(out);
}

// True when `program` is an executable file in one of $PATH's directories.
bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::string dirs = path;
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
    if (::access((std::filesystem::path(dir) / program).c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

// Encodes png_dir/frame_*.png into an H.264 MP4 with ffmpeg (run without a shell).
bool write_video(const std::string& png_dir, const std::string& video, double fps, std::string& error) {
  const std::string rate = std::to_string(fps);
  const std::string pattern = (std::filesystem::path(png_dir) / "frame_*.png").string();
  std::vector<std::string> args{"ffmpeg", "-y", "-loglevel", "error", "-framerate", rate,
                                "-pattern_type", "glob", "-i", pattern, "-pix_fmt", "yuv420p",
                                "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", video};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, argv.data(), environ) != 0) {
    error = "--video: ffmpeg could not be started (is it installed?)";
    return false;
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    error = "--video " + video + ": ffmpeg failed";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"fluidcast-headless: renders a fluidcast stream, a recording or synthetic frames off-screen (EGL) "
               "with either renderer (--renderer): metaballs (marching cubes in a geometry or compute shader, "
               "or on the CPU) or screen-space (particle depth and thickness, smoothed and shaded); writes PNGs, "
               "stats and a video."};
  std::string log_level = "info";
  fluidcast::client::FrameSourceOptions source_options;
  int frames = 10;
  std::string png_dir;
  int every = 1;
  int width = 640, height = 480;
  fluidcast::client::RenderOptions render_options;
  std::string stats_json;
  std::string mesh_out;
  double frame_timeout = 15;
  std::string video;
  fluidcast::app::add_log_level_option(app, log_level);
  fluidcast::client::add_frame_source_options(app, source_options);
  app.add_option("--frames", frames,
                 "Frames to take from the source, counting from the first one received (a recording: from its "
                 "start), then exit")
      ->check(CLI::Range(1, 1'000'000));
  app.add_option("--png-dir", png_dir, "Directory for frame_NNNNNN.png");
  app.add_option("--every", every,
                 "Render (and write) every K-th of those frames: the 1st, the K+1-th, ...; the others are not drawn. "
                 "From a server they are queued, so a run that draws slower than frames arrive still gets each one")
      ->check(CLI::Range(1, 1'000'000));
  app.add_option("--width", width, "Image width")->check(CLI::Range(16, 8192));
  app.add_option("--height", height, "Image height")->check(CLI::Range(16, 8192));
  fluidcast::client::add_render_options(app, render_options, /*with_iso=*/true);
  app.add_option("--timeout", frame_timeout, "Give up when no frame arrives for this many seconds")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--video", video, "Also encode the PNGs into this MP4 (needs ffmpeg and --png-dir)");
  app.add_option("--stats-json", stats_json, "Per-frame stats as JSON lines (with --overlay, its panels' rectangles too)");
  bool with_overlay = false;
  app.add_flag("--overlay", with_overlay,
               "Draw the viewer's status panel (and a replay's timeline) into the PNGs and the video; without it they "
               "show the fluid alone");
  app.add_option("--mesh-out", mesh_out, "Directory for the emitted triangles as mesh_NNNNNN.ply");
  app.footer("Exit status: 0 done; 2 bad options or files; 3 no usable GL (EGL); 4 the frame source failed (the "
             "server went away, no frame in time, a recording that cannot be read); 5 an output could not be written.");
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);
  if (!video.empty() && png_dir.empty()) {
    spdlog::error("--video {} needs --png-dir (the frames it is made of)", video);
    return 2;
  }
  // Before any rendering: a run of minutes must not end in "ffmpeg could not be started".
  if (!video.empty() && !on_path("ffmpeg")) {
    spdlog::error("--video {} needs ffmpeg, which is not on PATH (install it, e.g. apt-get install ffmpeg, or drop "
                  "--video: the PNGs in --png-dir are written either way)",
                  video);
    return 2;
  }

  if (!mesh_out.empty() && render_options.surface_renderer() != fluidcast::client::SurfaceRenderer::metaballs) {
    spdlog::error("--mesh-out {} needs --renderer metaballs (the screen-space renderer makes no triangles)", mesh_out);
    return 2;
  }
  std::string error;
  source_options.client_name = "fluidcast-headless";
  source_options.exit_when_gone = true;
  // Connected before GL is up (which takes seconds on llvmpipe): the frames that arrive meanwhile
  // wait in the queue, and the run starts at the first one received.
  source_options.pick_every = static_cast<std::uint32_t>(every);
  auto source = fluidcast::client::open_frame_source(source_options, error);
  if (!source) {
    spdlog::error("{}", error);
    return 2;
  }
  for (const std::string* dir : {&png_dir, &mesh_out}) {
    std::error_code ec;
    if (!dir->empty() && !std::filesystem::create_directories(*dir, ec) && ec) {
      spdlog::error("{}: cannot create directory ({})", *dir, ec.message());
      return 2;
    }
  }
  std::FILE* stats_file = nullptr;
  if (!stats_json.empty()) {
    stats_file = std::fopen(stats_json.c_str(), "w");
    if (stats_file == nullptr) {
      spdlog::error("{}: cannot open for writing", stats_json);
      return 2;
    }
  }
  auto context = fluidcast::platform::EglContext::create(error);
  if (!context) {
    spdlog::error("{}", error);
    return 3;
  }
  if (spdlog::get_level() <= spdlog::level::debug) fluidcast::gl::enable_debug_output();
  spdlog::info("EGL {} platform, renderer {}", context->platform_name(), context->renderer_name());
  auto frame_renderer = fluidcast::client::FrameRenderer::create(render_options.surface_renderer(), error);
  if (!frame_renderer) {
    spdlog::error("{}", error);
    return 3;
  }
  fluidcast::render::OffscreenTarget target(width, height);
  if (!target.complete()) {
    spdlog::error("GL: the off-screen framebuffer ({}x{}) is incomplete", width, height);
    return 3;
  }
  std::unique_ptr<fluidcast::ui::Overlay> overlay;
  std::optional<fluidcast::ui::ViewerModel> model;
  const auto started = std::chrono::steady_clock::now();
  const auto seconds_now = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  if (with_overlay) {
    overlay = fluidcast::ui::Overlay::create(nullptr, error);
    if (!overlay) {
      spdlog::error("--overlay: {}", error);
      return 3;
    }
    // The headless client only shows; it sends no control.
    model.emplace([](fluidcast::wire::ControlAction, double) -> std::uint32_t { return 0; }, seconds_now());
    model->set_renderer_name(context->renderer_name());
    model->set_interactive(false);
  }
  fluidcast::render::OrbitCamera camera;
  bool have_scene = false;
  fluidcast::SceneInfoData scene;
  int rendered = 0;
  // The frames of the run are the source's indices 0 .. frames-1; those picked are 0, every, ...
  const auto total = static_cast<std::uint64_t>(frames);
  const auto step = static_cast<std::uint64_t>(every);
  std::uint64_t next_index = 0;
  auto last_frame_at = std::chrono::steady_clock::now();
  fluidcast::app::install_stop_signals();
  while (next_index < total) {
    // Ctrl-C or SIGTERM: what was written so far is closed as at a normal end (the tap's footer).
    if (const int sig = fluidcast::app::stop_signal(); sig != 0) {
      spdlog::info("stopping on signal {} after {} of {} frames", sig, next_index, frames);
      break;
    }
    auto input = source->poll();
    if (!input) {
      if (!source->alive()) {
        if (!source_options.replay.empty()) break;  // the whole recording is rendered
        spdlog::error("frame source ended after {} of {} frames: {}", next_index, frames, source->status());
        return 4;
      }
      if (std::chrono::steady_clock::now() - last_frame_at > std::chrono::duration<double>(frame_timeout)) {
        spdlog::error("no frame for {} s after {} of {} frames: {}", frame_timeout, next_index, frames,
                      source->status());
        return 4;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    last_frame_at = std::chrono::steady_clock::now();
    if (input->index >= total) break;         // a recording's or synthetic frame past the run
    if (input->index % step != 0) continue;   // not picked: not drawn
    const std::uint64_t index = input->index;
    if (input->frame == nullptr) {
      spdlog::error("frame {} failed verification", index);
      return 4;
    }
    if (!have_scene || !(input->scene == scene)) {
      scene = input->scene;
      frame_renderer->set_scene(scene);
      fluidcast::client::apply_render_options(render_options, *frame_renderer);
      const auto& d = scene.domain;
      camera.frame_box({d.min.x, d.min.y, d.min.z}, {d.max.x, d.max.y, d.max.z});
      have_scene = true;
    }
    frame_renderer->update(input->bytes, *input->frame);
    // The simulated (and the video's) time between two rendered frames.
    const double frame_step = static_cast<double>(every) / static_cast<double>(scene.frame_rate > 0 ? scene.frame_rate : 30.0f);
    camera.advance(frame_step);
    target.bind();
    frame_renderer->draw(camera, width, height);
    const bool metaballs = frame_renderer->in_use() == fluidcast::client::SurfaceRenderer::metaballs;
    // The screen-space renderer has no grid and no triangles: its rows say so with zeros.
    fluidcast::render::FrameStats stats = metaballs ? frame_renderer->metaballs().stats() : fluidcast::render::FrameStats{};
    if (!metaballs) {
      const auto& ss = frame_renderer->screen_space().stats();
      stats.sequence = ss.sequence;
      stats.particles = ss.particles;
      stats.upload_ms = ss.upload_ms;
      stats.draw_ms = ss.draw_ms;
    }
    std::string overlay_json;
    if (overlay) {
      const double now = seconds_now();
      model->on_scene(scene);
      model->on_report(source->report());
      model->on_frame(input->frame->sim_time(), input->frame->sequence(), stats.particles);
      overlay->draw(*model, width, height, now, frame_step);
      model->on_draw(stats.triangles, now);
      // Where the overlay is, so that a reader can tell its pixels from the render's.
      overlay_json = ",\"overlay\":[";
      for (std::size_t i = 0; i < overlay->rects().size(); ++i) {
        const auto& r = overlay->rects()[i];
        overlay_json += fmt::format("{}[{},{},{},{}]", i == 0 ? "" : ",", r.x, r.y, r.width, r.height);
      }
      overlay_json += "]";
    }
    if (!png_dir.empty()) {
      const auto pixels = target.read_rgba();
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06llu.png", static_cast<unsigned long long>(index));
      if (!fluidcast::render::write_png((std::filesystem::path(png_dir) / name).string(), width, height, pixels, error)) {
        spdlog::error("{}", error);
        return 5;
      }
    }
    if (!mesh_out.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "mesh_%06llu.ply", static_cast<unsigned long long>(index));
      const std::string path = (std::filesystem::path(mesh_out) / name).string();
      if (!write_ply(path, frame_renderer->metaballs().capture_triangles())) {
        spdlog::error("{}: cannot write PLY", path);
        return 5;
      }
    }
    if (stats_file != nullptr) {
      // Cumulative: frames the server dropped for this client, and frames that came but were not
      // rendered (a newer one replaced them first).
      const auto counts = source->report();
      std::fprintf(stats_file,
                   "{\"frame\":%llu,\"sequence\":%llu,\"frames_dropped\":%llu,\"frames_skipped\":%llu,\"sim_time\":%.6f,"
                   "\"particles\":%zu,\"active_cells\":%zu,\"triangles\":%zu,"
                   "\"drawn_triangles\":%zu,\"occlusion_culled\":%s,\"upload_ms\":%.3f,\"field_ms\":%.3f,\"cells_ms\":%.3f,"
                   "\"marching_cubes_ms\":%.3f,\"draw_ms\":%.3f,\"renderer\":\"%s\"%s}\n",
                   static_cast<unsigned long long>(index), static_cast<unsigned long long>(stats.sequence),
                   static_cast<unsigned long long>(counts.frames_dropped),
                   static_cast<unsigned long long>(counts.frames_skipped), input->frame->sim_time(), stats.particles,
                   stats.active_cells,
                   stats.triangles, stats.drawn_triangles, stats.occlusion_culled ? "true" : "false", stats.upload_ms,
                   stats.field_ms, stats.cells_ms, stats.marching_cubes_ms, stats.draw_ms,
                   fluidcast::client::surface_renderer_name(frame_renderer->in_use()), overlay_json.c_str());
    }
    ++rendered;
    next_index = index + step;
  }
  if (stats_file != nullptr) std::fclose(stats_file);
  const auto counts = source->report();
  spdlog::info("rendered {} frames (every {}, from the first); {} received, {} dropped by the server, {} skipped here "
               "(rendering slower than they came)", rendered, every, counts.frames_received, counts.frames_dropped,
               counts.frames_skipped);
  // The frames that read back were rendered; the damage is an error all the same.
  if (!fluidcast::client::all_frames_readable(counts, source_options)) return 4;
  source.reset();  // closes a --record tap (summary and footer) before we report success
  if (!video.empty()) {
    const double fps = (scene.frame_rate > 0 ? scene.frame_rate : 30.0) / every;
    if (!write_video(png_dir, video, fps, error)) {
      spdlog::error("{}", error);
      return 5;
    }
    spdlog::info("wrote {}", video);
  }
  return 0;
} catch (const std::exception& e) {
  // Whatever the recording reader, the network or GL raised that nothing above handled: a clear
  // message and exit status 4 (the frame source failed), never an abort.
  spdlog::error("fluidcast-headless: {}", e.what());
  return 4;
}
