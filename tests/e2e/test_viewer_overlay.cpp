// The viewer as a person sees it: the first screenshot of a slow scene shows its fluid; the
// overlay changes pixels only inside its own panels; the timeline's seek goes to a real replay
// server and the shown time follows its answer.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <thread>

#include "e2e_support.hpp"
#include "mcap/recording_reader.hpp"
#include "recording_frame_sources.hpp"
#include "stream_frame_source.hpp"
#include "ui/viewer_model.hpp"

namespace fluidcast::testing {
namespace {

using namespace std::chrono_literals;

struct Rect {
  int x, y, w, h;
  [[nodiscard]] bool contains(int px, int py, int margin) const {
    return px >= x - margin && px < x + w + margin && py >= y - margin && py < y + h + margin;
  }
};

// The "overlay":[[x,y,w,h],...] of one stats line.
std::vector<Rect> overlay_rects(const std::string& line) {
  std::vector<Rect> rects;
  const auto at = line.find("\"overlay\":[");
  if (at == std::string::npos) return rects;
  // (No std::regex: GCC 12 warns inside it at -O1 with the sanitizers, and warnings are errors.)
  const char* p = line.c_str() + at + 11;
  Rect r{};
  int used = 0;
  while (std::sscanf(p, "[%d,%d,%d,%d]%n", &r.x, &r.y, &r.w, &r.h, &used) == 4) {
    rects.push_back(r);
    p += used;
    if (*p == ',') ++p;
  }
  return rects;
}

std::string record_synthetic(const std::string& dir) {
  const std::string path = dir + "/run.mcap";
  const auto result = run_program(FLUIDCAST_SERVER_EXE,
                                  {"--scene", "synthetic:60", "--pace", "max", "--duration", "2", "--port", "0",
                                   "--record", path},
                                  120s);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  return path;
}

// The same frames rendered with and without --overlay: every pixel that differs lies inside a
// panel the overlay reported (1 px of anti-aliasing around it allowed), and the panels do show.
TEST(ViewerOverlay, HeadlessOverlayChangesOnlyThePixelsInsideItsPanels) {
  const std::string dir = scratch_dir();
  const std::string recording = record_synthetic(dir);
  for (const bool overlay : {false, true}) {
    const std::string name = overlay ? "with" : "without";
    std::vector<std::string> args{"--replay", recording, "--frames", "6", "--png-dir", dir + "/" + name,
                                  "--stats-json", dir + "/" + name + ".jsonl", "--grid", "40", "--width", "480",
                                  "--height", "360"};
    if (overlay) args.push_back("--overlay");
    const auto result = run_program(FLUIDCAST_HEADLESS_EXE, args, 120s, headless_env());
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  std::ifstream with_stats(dir + "/with.jsonl"), without_stats(dir + "/without.jsonl");
  std::string with_line, without_line;
  int frame = 0;
  for (; std::getline(with_stats, with_line) && std::getline(without_stats, without_line); ++frame) {
    EXPECT_EQ(without_line.find("\"overlay\""), std::string::npos) << "no overlay, no rectangles";
    const auto rects = overlay_rects(with_line);
    // A replay: the status panel and the timeline.
    ASSERT_EQ(rects.size(), 2u) << with_line;
    char png[32];
    std::snprintf(png, sizeof png, "/frame_%06d.png", frame);
    const Image a = read_png(dir + "/without" + png), b = read_png(dir + "/with" + png);
    ASSERT_EQ(a.width, 480);
    ASSERT_EQ(b.width, 480);
    std::size_t outside = 0, inside = 0, panel_area = 0;
    for (const auto& r : rects) panel_area += static_cast<std::size_t>(r.w) * static_cast<std::size_t>(r.h);
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        const std::size_t i = 4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(a.width) + x);
        if (std::equal(a.rgba.begin() + i, a.rgba.begin() + i + 3, b.rgba.begin() + i)) continue;
        const bool in_panel = std::any_of(rects.begin(), rects.end(), [&](const Rect& r) { return r.contains(x, y, 1); });
        ++(in_panel ? inside : outside);
      }
    EXPECT_EQ(outside, 0u) << "frame " << frame << ": pixels changed outside the overlay's panels";
    EXPECT_GT(static_cast<double>(inside), 0.3 * static_cast<double>(panel_area))
        << "frame " << frame << ": the panels hardly show";
  }
  EXPECT_EQ(frame, 6);
}

// A viewer under Xvfb attached to a scene whose first step takes seconds (large_dam_break, 128k
// particles):
// its first screenshot is frame 0, the initial state, and shows the fluid. The bar is the fluid
// the headless client finds in the same frame at the same size (the known frame), halved for the
// difference between a window's and an off-screen camera start.
TEST(ViewerOverlay, ViewerFirstScreenshotOfASlowSceneShowsItsFluid) {
  const std::string dir = scratch_dir();
  std::uint16_t port = 0;
  auto server = start_server({"--scene", "large_dam_break"}, port);
  ASSERT_NE(port, 0) << server->output();
  const std::string endpoint = "127.0.0.1:" + std::to_string(port);
  const auto known = run_program(FLUIDCAST_HEADLESS_EXE,
                                 {"--connect", endpoint, "--frames", "1", "--png-dir", dir + "/known", "--width", "320",
                                  "--height", "240", "--grid", "48", "--stats-json", dir + "/known.jsonl"},
                                 120s, headless_env());
  ASSERT_EQ(known.exit_code, 0) << known.output;
  std::ifstream stats(dir + "/known.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(stats, line));
  ASSERT_NE(line.find("\"sim_time\":0.000000"), std::string::npos) << "the known frame is not frame 0: " << line;
  const double reference = fluid_fraction(read_png(dir + "/known/frame_000000.png"));
  ASSERT_GT(reference, 0.01) << "the headless render of frame 0 shows no fluid";

  const std::vector<std::string> env = viewer_env();
  const auto viewer = run_program("/usr/bin/xvfb-run",
                                  {"-a", "-s", "-screen 0 1024x768x24", FLUIDCAST_VIEWER_EXE, "--connect", endpoint,
                                   "--frames", "1", "--grid", "48", "--width", "320", "--height", "240",
                                   "--no-overlay", "--screenshot", dir + "/first.png"},
                                  120s, env);
  ASSERT_EQ(viewer.exit_code, 0) << viewer.output;
  const Image shot = read_png(dir + "/first.png");
  ASSERT_EQ(shot.width, 320);
  EXPECT_GT(fluid_fraction(shot), 0.5 * reference) << "the viewer's first screenshot shows (almost) no fluid";
  // The server is inside its first steps; the ChildProcess kills it.
}

// The viewer with --frames N on a local replay shorter than N frames: it ends at the replay's
// end (paused on the last frame) with a warning and its screenshot, instead of waiting forever.
TEST(ViewerOverlay, ViewerFramesEndsAtTheEndOfALocalReplay) {
  const std::string dir = scratch_dir();
  const std::string recording = record_synthetic(dir);  // 2 s, 120 frames
  const std::vector<std::string> env = viewer_env();
  const auto t0 = std::chrono::steady_clock::now();
  const auto viewer = run_program("/usr/bin/xvfb-run",
                                  {"-a", "-s", "-screen 0 1024x768x24", FLUIDCAST_VIEWER_EXE, "--replay", recording,
                                   "--frames", "100000", "--grid", "32", "--width", "320", "--height", "240",
                                   "--screenshot", dir + "/end.png"},
                                  120s, env);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(viewer.exit_code, 0) << viewer.output;
  EXPECT_NE(viewer.output.find("the source ended after"), std::string::npos) << viewer.output;
  EXPECT_GE(seconds, 1.9) << "a paced replay of 2 s cannot end sooner";
  EXPECT_EQ(read_png(dir + "/end.png").width, 320);
}

// The timeline against a real replay server: a seek goes out as Control{Seek}, the shown time
// becomes the time of the server's ControlAck (the recorded frame it landed on), and the frames
// that follow come from there.
TEST(ViewerOverlay, TimelineSeekThroughAReplayServerShowsWhereTheServerWent) {
  const std::string dir = scratch_dir();
  const std::string recording = record_synthetic(dir);
  std::uint16_t port = 0;
  auto server = start_server({"--replay", recording, "--allow-control", "--loop"}, port);
  ASSERT_NE(port, 0) << server->output();
  client::ClientOptions options;
  options.port = port;
  options.client_name = "timeline-test";
  client::StreamFrameSource source(options, /*exit_when_gone=*/true);
  ui::ViewerModel model([&](wire::ControlAction action, double value) { return source.control(action, value); });

  const auto pump = [&](std::chrono::milliseconds how_long, const std::function<bool()>& done) {
    const auto deadline = std::chrono::steady_clock::now() + how_long;
    while (std::chrono::steady_clock::now() < deadline) {
      model.on_report(source.report());
      if (auto input = source.poll(); input && input->frame != nullptr) {
        model.on_scene(input->scene);
        model.on_frame(input->frame->sim_time(), input->frame->sequence(), 60);
      }
      if (done()) return true;
      std::this_thread::sleep_for(2ms);
    }
    return false;
  };
  ASSERT_TRUE(pump(10s, [&] { return model.have_scene() && model.control_enabled(); })) << source.status();
  ASSERT_TRUE(model.is_replay());
  ASSERT_TRUE(model.timeline_enabled());
  EXPECT_NEAR(model.scene().end_time, 2.0, 0.05);

  model.toggle_pause();
  ASSERT_TRUE(pump(5s, [&] { return model.server_paused(); })) << "no ControlAck for Pause";
  const double before = model.shown_time();
  const double target = before < 1.0 ? 1.5 : 0.5;
  model.seek(target);
  EXPECT_TRUE(model.seek_pending());
  ASSERT_TRUE(pump(5s, [&] { return !model.seek_pending(); })) << "no ControlAck for Seek";
  // The recording has a frame every 1/60 s: the server lands on one next to the target.
  EXPECT_NEAR(model.shown_time(), target, 1.0 / 60 + 1e-6);
  EXPECT_NEAR(model.timeline_fraction(), target / model.scene().end_time, 0.02);
  // Paused, the seek also stepped: the frame there arrives and the shown time stays by the target.
  ASSERT_TRUE(pump(5s, [&] { return std::abs(model.figures().sim_time - target) < 2.0 / 60; }))
      << "no frame near the target; newest at " << model.figures().sim_time;
  EXPECT_NEAR(model.shown_time(), target, 2.0 / 60);
  server->signal(SIGINT);
  EXPECT_EQ(server->wait_exit(5s), 0) << server->output();
}

/// Runs a viewer's loop over a local paced replay for `how_long`: polls, hands the model each
/// frame and the source's report, as the viewer does. Returns the frames shown.
int pump_local_replay(client::ReplayFrameSource& source, ui::ViewerModel& model, std::chrono::milliseconds how_long) {
  int frames = 0;
  const auto deadline = std::chrono::steady_clock::now() + how_long;
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto input = source.poll(); input && input->frame != nullptr) {
      model.on_scene(input->scene);
      model.on_frame(input->frame->sim_time(), input->frame->sequence(), 60);
      ++frames;
    }
    model.on_report(source.report());
    std::this_thread::sleep_for(1ms);
  }
  return frames;
}

// The viewer's --replay without a server: the file plays at its own pace and answers the
// timeline's controls itself, as a replay server would.
TEST(ViewerOverlay, LocalReplayPlaysAtItsPaceAndAnswersTheTimeline) {
  const std::string dir = scratch_dir();
  const std::string recording = record_synthetic(dir);  // 2 s at 60 frames/s
  client::ReplayFrameSource source(recording, /*paced=*/true);
  ui::ViewerModel model([&](wire::ControlAction action, double value) { return source.control(action, value); });
  int frames = 0;
  const auto pump = [&](std::chrono::milliseconds how_long) { frames += pump_local_replay(source, model, how_long); };
  const auto t0 = std::chrono::steady_clock::now();
  pump(300ms);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(model.timeline_enabled());
  // Paced: no further than the wall time (plus a frame), not all 120 frames at once.
  EXPECT_LE(model.shown_time(), wall + 1.0 / 60);
  EXPECT_GT(model.shown_time(), 0.0);

  model.toggle_pause();
  pump(20ms);
  ASSERT_TRUE(model.server_paused());
  const int paused_frames = frames;
  const double paused_at = model.shown_time();
  pump(200ms);
  EXPECT_EQ(frames, paused_frames) << "frames came while paused";

  model.seek(1.5);  // paused: the seek also steps, so its frame is shown
  pump(50ms);
  EXPECT_FALSE(model.seek_pending());
  EXPECT_NEAR(model.shown_time(), 1.5, 1.0 / 60 + 1e-6);
  EXPECT_NEAR(model.figures().sim_time, 1.5, 1.0 / 60 + 1e-6) << "the frame at the target was not shown";
  EXPECT_NE(model.shown_time(), paused_at);

  model.set_speed(4);
  pump(20ms);
  EXPECT_DOUBLE_EQ(model.speed(), 4);
  model.toggle_pause();  // resume at 4x: the remaining 0.5 s take an eighth of a second
  pump(400ms);
  EXPECT_NEAR(model.shown_time(), model.scene().end_time, 1e-9) << "did not reach the end at 4x";
  EXPECT_TRUE(model.server_paused()) << "a local replay stops on its last frame";
  model.set_speed(1000);
  pump(20ms);
  EXPECT_FALSE(model.timeline_enabled()) << "an impossible speed is refused";
  EXPECT_NE(model.refusal().find("speed 1000"), std::string::npos) << model.refusal();
}

// The status line's "frame N of M" names the frame on screen, whose time the panel and the
// timeline show: after a seek while playing, after play from a seek while paused, and after play
// from the end (#32: they disagreed after seek and play).
TEST(ViewerOverlay, LocalReplayFrameNumberAgreesWithTheShownTime) {
  const std::string dir = scratch_dir();
  const std::string recording = record_synthetic(dir);  // 2 s at 60 frames/s
  const mcap::RecordingReader reader(recording);
  client::ReplayFrameSource source(recording, /*paced=*/true);
  ui::ViewerModel model([&](wire::ControlAction action, double value) { return source.control(action, value); });
  const auto pump = [&](std::chrono::milliseconds how_long) { pump_local_replay(source, model, how_long); };
  // The time of the frame the status names (it counts from 1); log times are whole ns.
  const auto named_time = [&]() -> double {
    const std::string status = source.status();
    const auto at = status.find("(frame ");
    if (at == std::string::npos) return -1;
    const std::size_t n = std::stoul(status.substr(at + 7));
    return n >= 1 && n <= reader.frame_count() ? reader.frame_time(n - 1) : -1;
  };
  pump(200ms);
  EXPECT_NEAR(named_time(), model.shown_time(), 1e-6) << source.status();
  model.seek(1.0);  // playing
  pump(100ms);
  EXPECT_NEAR(model.shown_time(), 1.1, 0.08);
  EXPECT_NEAR(named_time(), model.shown_time(), 1e-6) << source.status();
  model.toggle_pause();
  pump(20ms);
  model.seek(0.5);  // paused: seek and step
  pump(20ms);
  EXPECT_NEAR(model.shown_time(), 0.5, 1.0 / 60 + 1e-6);
  EXPECT_NEAR(named_time(), model.shown_time(), 1e-6) << source.status();
  model.toggle_pause();  // play from the seek
  pump(100ms);
  EXPECT_NEAR(model.shown_time(), 0.6, 0.08);
  EXPECT_NEAR(named_time(), model.shown_time(), 1e-6) << source.status();
  model.set_speed(8);
  pump(300ms);  // to the end, where it pauses
  ASSERT_TRUE(model.server_paused());
  EXPECT_NEAR(named_time(), model.shown_time(), 1e-6) << source.status();
  model.seek(1.0);  // at the end, paused: seek (and step), then play at once
  model.toggle_pause();
  pump(40ms);
  EXPECT_NEAR(model.shown_time(), 1.0, 0.5) << "play after a seek from the end starts at the seek";
  EXPECT_NEAR(named_time(), model.shown_time(), 1e-6) << source.status();
}

}  // namespace
}  // namespace fluidcast::testing
