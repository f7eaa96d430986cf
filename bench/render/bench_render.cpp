// fluidcast-bench-render: ms per frame of the accelerated pipeline (with each field pass: CPU or
// compute shaders, and each marching-cubes stage: geometry shader, compute shader or cpu) and the
// seed pipeline for synthetic frames, split into upload, field, active cells, marching cubes (the
// geometry shader with the rasterizer off, or the compute or cpu stage's pass) and shading (the rest
// of the full draw); medians over --frames frames. The CPU columns are load-independent measures
// of work: the calling thread's CPU time in the full draw (llvmpipe's vertex, geometry and setup
// stages run there, serially) and the whole process's CPU time for the frame (update, the cpu
// stage's mesh for the camera, and the full draw, every thread; run with OMP_WAIT_POLICY=passive
// so that idle OpenMP threads do not spin). Before 2026-12-16 15:00 the cpu stage's mesh for the
// camera ran in an uncounted draw, so its frame CPU left that pass out.
#include <time.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "app/logging.hpp"
#include "platform/egl_context.hpp"
#include "render/metaball_renderer.hpp"
#include "mcap/recording_reader.hpp"
#include "protocol/message_parser.hpp"
#include "render/offscreen_target.hpp"
#include "render/screen_space_renderer.hpp"
#include "render/synthetic_frame_source.hpp"

namespace {

using namespace fluidcast;

double cpu_ms(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Row {
  std::string pipeline;
  std::string field_pass;
  std::string stage;
  std::string occlusion;  // the cpu stage's occlusion culling: auto, on, off; "-" for the other stages
  std::uint32_t balls = 0;
  int grid = 0;
  bool culled = false;  // whether the last frame culled (auto decides per frame)
  double upload = 0, field = 0, cells = 0, marching_cubes = 0, shading = 0, total = 0;
  double draw_cpu_main = 0, frame_cpu = 0;
  std::size_t triangles = 0;
  std::size_t drawn_triangles = 0;
  bool skipped = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluidcast-bench-render: rendering ms per frame: the metaball pipelines (accelerated vs seed, "
               "their field passes and marching-cubes stages) and the screen-space renderer."};
  std::string log_level = "warn";
  std::vector<std::uint32_t> balls{100, 1000, 10000, 100000};
  std::vector<int> grids{32, 64, 80, 128};
  std::vector<std::string> pipelines{"accelerated", "seed"};
  std::vector<std::string> field_passes{"cpu", "compute"};
  std::vector<std::string> stages{"geometry", "compute", "cpu"};
  std::vector<std::string> occlusion{"auto"};
  std::vector<std::string> renderers{"metaballs"};
  std::vector<std::string> depth_filters{"narrow-range"};
  std::string replay;
  int replay_frame = -1;
  int frames = 5;
  int width = 640, height = 480;
  double max_seed_evaluations = 1.5e9;
  bool json = false;
  fluidcast::app::add_log_level_option(app, log_level);
  app.add_option("--balls", balls, "Ball counts");
  app.add_option("--grids", grids, "Grid resolutions (cells along the box)");
  app.add_option("--pipelines", pipelines, "Pipelines")->check(CLI::IsMember({"accelerated", "seed"}));
  app.add_option("--field-passes", field_passes, "The accelerated pipeline's field passes")
      ->check(CLI::IsMember({"cpu", "compute"}));
  app.add_option("--marching-cubes", stages,
                 "The accelerated pipeline's marching-cubes stages: geometry (shader, every draw), compute (shader, once per "
                 "frame), cpu (threads, once per frame)")
      ->check(CLI::IsMember({"geometry", "compute", "cpu"}));
  app.add_option("--occlusion-culling", occlusion,
                 "The cpu stage's occlusion culling (triangles behind nearer ones at every pixel centre left out): auto "
                 "(the renderer's default: where the frame has at least half a triangle per pixel), on, off, or several")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--renderers", renderers,
                 "metaballs (the pipelines and stages above) and / or screen-space (one row per depth filter; "
                 "grids do not apply)")
      ->check(CLI::IsMember({"metaballs", "screen-space"}));
  app.add_option("--depth-filters", depth_filters, "The screen-space renderer's depth filters")
      ->check(CLI::IsMember({"narrow-range", "bilateral", "none"}));
  app.add_option("--replay", replay, "A recording: its frame --replay-frame instead of synthetic balls (--balls ignored)")
      ->check(CLI::ExistingFile);
  app.add_option("--replay-frame", replay_frame, "The recording's frame to draw (default: the last)");
  app.add_option("--frames", frames, "Measured frames per case (after one warm-up)")->check(CLI::Range(1, 1000));
  app.add_option("--width", width, "Image width");
  app.add_option("--height", height, "Image height");
  app.add_option("--max-seed-evaluations", max_seed_evaluations,
                 "Skip seed cases above this many ball-corner evaluations per frame (8 G^3 N)");
  app.add_flag("--json", json, "Print JSON instead of a table");
  CLI11_PARSE(app, argc, argv);
  fluidcast::app::apply_log_level(log_level);

  std::string error;
  auto context = platform::EglContext::create(error);
  if (!context) {
    spdlog::error("{}", error);
    return 3;
  }
  auto renderer = render::MetaballRenderer::create(error);
  if (!renderer) {
    spdlog::error("{}", error);
    return 3;
  }
  render::OffscreenTarget target(width, height);
  render::OrbitCamera camera;
  camera.frame_box({0, 0, 0}, {1, 1, 1});
  std::vector<Row> rows;
  using Variant = std::tuple<std::string, std::string, std::string, std::string>;  // pipeline, field pass, stage, occlusion
  std::vector<Variant> variants;
  const bool with_metaballs = std::find(renderers.begin(), renderers.end(), "metaballs") != renderers.end();
  for (const std::string& pipeline_name : with_metaballs ? pipelines : std::vector<std::string>{}) {
    if (pipeline_name == "seed") {
      variants.emplace_back(pipeline_name, "-", "geometry", "-");
    } else {
      for (const std::string& pass : field_passes) {
        for (const std::string& stage : stages) {
          // The compute and cpu stages need the CPU field pass (the renderer would use the geometry shader).
          if (pass == "compute" && stage != "geometry") continue;
          if (stage != "cpu") {
            variants.emplace_back(pipeline_name, pass, stage, "-");
            continue;
          }
          for (const std::string& culling : occlusion) variants.emplace_back(pipeline_name, pass, stage, culling);
        }
      }
    }
  }
  if (std::find(renderers.begin(), renderers.end(), "screen-space") != renderers.end())
    for (const std::string& filter : depth_filters) variants.emplace_back("screen-space", filter, "-", "-");
  std::unique_ptr<render::ScreenSpaceRenderer> screen_space;
  if (std::find(renderers.begin(), renderers.end(), "screen-space") != renderers.end()) {
    screen_space = render::ScreenSpaceRenderer::create(error);
    if (!screen_space) {
      spdlog::error("{}", error);
      return 3;
    }
  }
  // A recorded frame instead of synthetic balls.
  std::optional<render::FrameInput> recorded;
  if (!replay.empty()) {
    try {
      mcap::RecordingReader reader(replay);
      if (reader.frame_count() == 0) throw std::runtime_error("no frames");
      const std::size_t index = replay_frame < 0 ? reader.frame_count() - 1
                                                 : std::min<std::size_t>(static_cast<std::size_t>(replay_frame),
                                                                         reader.frame_count() - 1);
      auto frame = reader.read_frame(index);
      recorded.emplace();
      recorded->scene = reader.scene_info();
      recorded->frame = message_root(frame.message->bytes())->payload_as_Frame();
      recorded->bytes = std::move(frame.message);
      balls = {static_cast<std::uint32_t>(particle_count(*recorded->frame))};
      const auto& d = recorded->scene.domain;
      camera.frame_box({d.min.x, d.min.y, d.min.z}, {d.max.x, d.max.y, d.max.z});
    } catch (const std::exception& e) {
      spdlog::error("--replay {}: {}", replay, e.what());
      return 2;
    }
  }
  camera.orbiting = false;
  // Cases outside, variants inside: on a shared machine the variants of one case run back to
  // back under the same load. The table lists them variant by variant.
  for (std::uint32_t n : balls) {
    for (int grid : grids) {
      for (const auto& [pipeline_name, field_pass_name, stage_name, occlusion_name] : variants) {
        if (pipeline_name == "screen-space") {
          // No grid: measured once per ball count, listed with the first grid.
          if (grid != grids.front()) continue;
          Row row{pipeline_name, field_pass_name, stage_name, occlusion_name, n, 0};
          (void)render::parse_depth_filter(field_pass_name, screen_space->settings().filter);
          screen_space->settings().timed_passes = true;
          render::SyntheticFrameSource source(n);
          std::vector<double> upload, total, draw_cpu_main, frame_cpu, field, cells, shading;
          for (int f = 0; f <= frames; ++f) {
            const auto input = recorded ? *recorded : source.frame_at(static_cast<std::uint64_t>(f));
            screen_space->set_scene(input.scene);
            const double process_start = cpu_ms(CLOCK_PROCESS_CPUTIME_ID);
            screen_space->update(*input.frame);
            target.bind();
            const double draw_start_main = cpu_ms(CLOCK_THREAD_CPUTIME_ID);
            screen_space->draw(camera, width, height);
            draw_cpu_main.push_back(cpu_ms(CLOCK_THREAD_CPUTIME_ID) - draw_start_main);
            frame_cpu.push_back(cpu_ms(CLOCK_PROCESS_CPUTIME_ID) - process_start);
            if (f == 0) continue;
            const auto& s = screen_space->stats();
            upload.push_back(s.upload_ms);
            total.push_back(s.upload_ms + s.draw_ms);
            field.push_back(s.particles_ms);  // the particle pass
            cells.push_back(s.smooth_ms);
            shading.push_back(s.composite_ms);
          }
          row.field = median(field);
          row.cells = median(cells);
          row.upload = median(upload);
          row.total = median(total);
          row.shading = median(shading);
          row.draw_cpu_main = median(draw_cpu_main);
          row.frame_cpu = median(frame_cpu);
          rows.push_back(row);
          if (!json) std::fprintf(stderr, "  screen-space/%s %u balls: %.1f ms\n", field_pass_name.c_str(), n, row.total);
          continue;
        }
        Row row{pipeline_name, field_pass_name, stage_name, occlusion_name, n, grid};
        render::Pipeline pipeline{};
        (void)render::parse_pipeline(pipeline_name, pipeline);
        render::FieldPass field_pass = render::FieldPass::cpu;
        (void)render::parse_field_pass(field_pass_name, field_pass);
        render::MarchingCubesStage stage{};
        (void)render::parse_marching_cubes_stage(stage_name, stage);
        const double evaluations = 8.0 * grid * grid * grid * static_cast<double>(n);
        // llvmpipe caps shader loops at 65535 iterations: the seed pass is wrong beyond that.
        if (pipeline == render::Pipeline::seed &&
            (evaluations > max_seed_evaluations || (context->renderer_name().find("llvmpipe") != std::string::npos && n > 65535))) {
          row.skipped = true;
          rows.push_back(row);
          continue;
        }
        render::SyntheticFrameSource source(n);
        std::vector<double> upload, field, cells, mc, shading, total, draw_cpu_main, frame_cpu;
        for (int f = 0; f <= frames; ++f) {
          const auto input = recorded ? *recorded : source.frame_at(static_cast<std::uint64_t>(f));
          renderer->set_scene(input.scene);
          renderer->settings().pipeline = pipeline;
          renderer->settings().field_pass = field_pass;
          renderer->settings().marching_cubes = stage;
          renderer->settings().grid = grid;
          if (!render::parse_occlusion_culling(occlusion_name, renderer->settings().occlusion_culling)) {
            renderer->settings().occlusion_culling = render::OcclusionCulling::automatic;  // "-": not the cpu stage
          }
          const double process_start = cpu_ms(CLOCK_PROCESS_CPUTIME_ID);
          renderer->update(*input.frame);
          const double update_cpu = cpu_ms(CLOCK_PROCESS_CPUTIME_ID) - process_start;
          target.bind();
          // The geometry stage's marching cubes: a draw with the rasterizer off. The compute
          // stage's ran in update() and the cpu stage's runs there and in prepare_view() (the
          // mesh for this camera), timed as such, so their draw is all shading.
          const bool compute = renderer->stats().marching_cubes_ms > 0;
          double discard_ms = 0, view_cpu = 0;
          if (compute) {
            const double view_start = cpu_ms(CLOCK_PROCESS_CPUTIME_ID);
            renderer->prepare_view(camera, width, height);
            view_cpu = cpu_ms(CLOCK_PROCESS_CPUTIME_ID) - view_start;
          } else {
            renderer->settings().rasterizer_discard = true;
            renderer->draw(camera, width, height);
            renderer->settings().rasterizer_discard = false;
            discard_ms = renderer->stats().draw_ms;
          }
          const double mc_ms = compute ? renderer->stats().marching_cubes_ms : discard_ms;
          const double draw_start = cpu_ms(CLOCK_PROCESS_CPUTIME_ID);
          const double draw_start_main = cpu_ms(CLOCK_THREAD_CPUTIME_ID);
          renderer->draw(camera, width, height);
          draw_cpu_main.push_back(cpu_ms(CLOCK_THREAD_CPUTIME_ID) - draw_start_main);
          frame_cpu.push_back(update_cpu + view_cpu + cpu_ms(CLOCK_PROCESS_CPUTIME_ID) - draw_start);
          const auto& s = renderer->stats();
          if (f == 0) continue;  // warm-up
          upload.push_back(s.upload_ms);
          field.push_back(s.field_ms);
          cells.push_back(s.cells_ms);
          mc.push_back(mc_ms);
          shading.push_back(std::max(0.0, s.draw_ms - discard_ms));
          total.push_back(s.upload_ms + s.field_ms + s.cells_ms + s.marching_cubes_ms + s.draw_ms);
          row.triangles = s.triangles;
          row.drawn_triangles = s.drawn_triangles;
          row.culled = s.occlusion_culled;
        }
        row.upload = median(upload);
        row.field = median(field);
        row.cells = median(cells);
        row.marching_cubes = median(mc);
        row.shading = median(shading);
        row.total = median(total);
        row.draw_cpu_main = median(draw_cpu_main);
        row.frame_cpu = median(frame_cpu);
        rows.push_back(row);
        if (!json) {
          std::fprintf(stderr, "  %s/%s/%s%s %u balls grid %d: %.1f ms\n", pipeline_name.c_str(), field_pass_name.c_str(),
                       stage_name.c_str(), occlusion_name == "-" ? "" : ("/occlusion " + occlusion_name).c_str(), n, grid,
                       row.total);
        }
      }
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [&](const Row& a, const Row& b) {
    const auto rank = [&](const Row& r) {
      return std::find(variants.begin(), variants.end(), Variant{r.pipeline, r.field_pass, r.stage, r.occlusion}) -
             variants.begin();
    };
    return rank(a) < rank(b);
  });
  if (json) {
    nlohmann::json out;
    out["renderer"] = context->renderer_name();
    out["width"] = width;
    out["height"] = height;
    out["frames"] = frames;
    for (const Row& r : rows) {
      out["cases"].push_back({{"pipeline", r.pipeline}, {"field_pass", r.field_pass}, {"marching_cubes_stage", r.stage}, {"occlusion_culling", r.occlusion}, {"occlusion_culled", r.culled}, {"balls", r.balls}, {"grid", r.grid}, {"skipped", r.skipped},
                              {"upload_ms", r.upload}, {"field_ms", r.field}, {"cells_ms", r.cells},
                              {"marching_cubes_ms", r.marching_cubes}, {"shading_ms", r.shading},
                              {"total_ms", r.total}, {"fps", r.total > 0 ? 1000.0 / r.total : 0.0},
                              {"draw_cpu_main_thread_ms", r.draw_cpu_main}, {"frame_cpu_ms", r.frame_cpu},
                              {"triangles", r.triangles}, {"drawn_triangles", r.drawn_triangles}});
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("renderer: %s, %dx%d, median of %d frames (ms)\n", context->renderer_name().c_str(), width, height, frames);
  std::printf("| pipeline | field pass | marching cubes in | occlusion culling | balls | grid | upload | field | cells | marching cubes | shading | total | fps | triangles | drawn | draw cpu, main thread | frame cpu, all threads |\n");
  std::printf("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (Row r : rows) {
    if (r.occlusion == "auto") r.occlusion = r.culled ? "auto: on" : "auto: off";
    if (r.skipped) {
      std::printf("| %s | %s | %s | %s | %u | %d | skipped (too slow or past llvmpipe's loop cap) ||||||||||| \n",
                  r.pipeline.c_str(), r.field_pass.c_str(), r.stage.c_str(), r.occlusion.c_str(), r.balls, r.grid);
      continue;
    }
    std::printf("| %s | %s | %s | %s | %u | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %zu | %zu | %.2f | %.2f |\n",
                r.pipeline.c_str(), r.field_pass.c_str(), r.stage.c_str(), r.occlusion.c_str(), r.balls, r.grid, r.upload,
                r.field, r.cells, r.marching_cubes, r.shading, r.total, r.total > 0 ? 1000.0 / r.total : 0.0, r.triangles,
                r.drawn_triangles, r.draw_cpu_main, r.frame_cpu);
  }
  return 0;
}
