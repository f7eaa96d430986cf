// A live SPH server and the headless client over loopback TCP: the client renders the stream
// into PNGs that show fluid where the scene has it, and that change as the fluid moves.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <png.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include "e2e_support.hpp"
#include "net/stream_client.hpp"

namespace fluidcast::testing {

Image read_png(const std::string& path) {
  Image image;
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&png, path.c_str()) == 0) return image;
  png.format = PNG_FORMAT_RGBA;
  image.rgba.resize(PNG_IMAGE_SIZE(png));
  if (png_image_finish_read(&png, nullptr, image.rgba.data(), 0, nullptr) == 0) {
    png_image_free(&png);
    return {};
  }
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  return image;
}

namespace {

using namespace std::chrono_literals;

std::size_t pixels_changed(const Image& a, const Image& b) {
  std::size_t changed = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
    int diff = 0;
    for (int c = 0; c < 3; ++c) diff += std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c]));
    if (diff > 30) ++changed;
  }
  return changed;
}

TEST(EndToEnd, LiveServerToHeadlessPngs) {
  const std::string dir = scratch_dir();
  std::uint16_t port = 0;
  // The report's demo scene, physics corrected: ~100 metaballs that keep moving. The server holds
  // its first step until the client joins, so the run starts at t = 0.
  auto server = start_server({"--scene", "seed_box", "--wait-for-clients", "1"}, port);
  ASSERT_NE(port, 0) << server->output();

  const auto result = run_program(
      FLUIDCAST_HEADLESS_EXE,
      {"--connect", "127.0.0.1:" + std::to_string(port), "--frames", "24", "--every", "8", "--png-dir",
       dir + "/png", "--width", "320", "--height", "240", "--grid", "48", "--stats-json", dir + "/stats.jsonl"},
      120s, headless_env());
  ASSERT_EQ(result.exit_code, 0) << result.output;

  std::vector<Image> images;
  for (const char* name : {"frame_000000.png", "frame_000008.png", "frame_000016.png"}) {
    images.push_back(read_png(dir + "/png/" + name));
    ASSERT_EQ(images.back().width, 320) << name << " missing or unreadable";
  }
  // seed_box: ~100 metaballs of radius 0.07 m in a 1 m box seen whole: the fluid covers a
  // visible but partial area of the image.
  for (const auto& image : images) {
    const double fraction = fluid_fraction(image);
    EXPECT_GT(fraction, 0.01) << "no fluid visible";
    EXPECT_LT(fraction, 0.6) << "fluid everywhere: a dome over the box, like the original program";
  }
  EXPECT_GT(pixels_changed(images[0], images[2]), 500u) << "the picture must change as the fluid moves";

  // Per-frame stats: one JSON line per rendered frame, the 1st, 9th and 17th received, though
  // GL came up (seconds on llvmpipe) after the stream began: none of them lost to a newer one.
  std::ifstream stats(dir + "/stats.jsonl");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(stats, line)) {
    EXPECT_NE(line.find("\"triangles\":"), std::string::npos);
    lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 3u) << "24 frames, every 8th drawn";
  const double frame_interval = 1.0 / 60;  // seed_box's frame rate
  for (std::size_t k = 0; k < lines.size(); ++k) {
    EXPECT_NE(lines[k].find("\"frame\":" + std::to_string(8 * k) + ","), std::string::npos) << lines[k];
    EXPECT_NE(lines[k].find("\"frames_skipped\":0,"), std::string::npos) << lines[k];
    const auto at = lines[k].find("\"sim_time\":");
    ASSERT_NE(at, std::string::npos) << lines[k];
    EXPECT_NEAR(std::stod(lines[k].substr(at + 11)), 8.0 * static_cast<double>(k) * frame_interval, 1e-4)
        << "the run starts at t = 0 and every 8th frame is 8 intervals on: " << lines[k];
  }

  server->signal(SIGINT);
  EXPECT_EQ(server->wait_exit(5s), 0) << server->output();
}

// A scene whose first step takes seconds (large_dam_break: 128k particles, its first frame builds
// an 80-layer column's pressure, over a second a frame here): the client's
// first frame is the initial state, sent as soon as it joins, and it shows the fluid.
TEST(EndToEnd, FirstFrameIsTheInitialStateSentBeforeTheFirstStep) {
  const std::string dir = scratch_dir();
  std::uint16_t port = 0;
  auto server = start_server({"--scene", "large_dam_break"}, port);
  ASSERT_NE(port, 0) << server->output();
  const auto result = run_program(FLUIDCAST_HEADLESS_EXE,
                                  {"--connect", "127.0.0.1:" + std::to_string(port), "--frames", "1", "--png-dir",
                                   dir + "/png", "--width", "320", "--height", "240", "--grid", "48", "--stats-json",
                                   dir + "/stats.jsonl"},
                                  120s, headless_env());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream stats(dir + "/stats.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(stats, line));
  EXPECT_NE(line.find("\"sim_time\":0.000000"), std::string::npos) << "not the initial state: " << line;
  EXPECT_NE(line.find("\"particles\":128000"), std::string::npos) << line;
  const Image image = read_png(dir + "/png/frame_000000.png");
  ASSERT_EQ(image.width, 320);
  EXPECT_GT(fluid_fraction(image), 0.01) << "an empty box";
  // The server is inside its first steps; a kill ends it (its SIGTERM would wait for the step).
}

// The viewer's --frames counts frames received, not draws: against a server slower than its draw
// loop it waits for them, and its screenshot shows fluid rather than the empty box it drew while
// waiting.
TEST(EndToEnd, ViewerFramesCountsFramesReceivedFromASlowServer) {
  const std::string dir = scratch_dir();
  std::uint16_t port = 0;
  auto server = start_server({"--scene", "synthetic:60", "--frame-rate", "4"}, port);
  ASSERT_NE(port, 0) << server->output();
  const std::vector<std::string> env = viewer_env();
  const auto t0 = std::chrono::steady_clock::now();
  const auto result = run_program("/usr/bin/xvfb-run",
                                  {"-a", "-s", "-screen 0 1024x768x24", FLUIDCAST_VIEWER_EXE, "--connect",
                                   "127.0.0.1:" + std::to_string(port), "--frames", "4", "--grid", "40", "--width",
                                   "320", "--height", "240", "--screenshot", dir + "/shot.png"},
                                  120s, env);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(result.exit_code, 0) << result.output;
  // The first frame comes at once (the latest one), the next three at 4 frames/s.
  EXPECT_GE(seconds, 0.7) << result.output;
  const auto at = result.output.find(" frames received");
  ASSERT_NE(at, std::string::npos) << result.output;
  const auto drew = result.output.rfind("viewer drew ", at);
  ASSERT_NE(drew, std::string::npos) << result.output;
  const int draws = std::atoi(result.output.c_str() + drew + 12);
  const int received = std::atoi(result.output.c_str() + result.output.rfind("; ", at) + 2);
  EXPECT_EQ(received, 4) << result.output;
  EXPECT_GT(draws, received) << "the draw loop should be faster than a 4 frames/s server";
  const Image shot = read_png(dir + "/shot.png");
  ASSERT_EQ(shot.width, 320);
  EXPECT_GT(fluid_fraction(shot), 0.002) << "the screenshot shows no fluid";
  server->signal(SIGINT);
  EXPECT_EQ(server->wait_exit(5s), 0) << server->output();
}

TEST(EndToEnd, HeadlessExitsWithAClearMessageWhenNoServer) {
  const auto result = run_program(FLUIDCAST_HEADLESS_EXE,
                                  {"--connect", "127.0.0.1:1", "--frames", "1", "--timeout", "2"}, 60s,
                                  headless_env());
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("127.0.0.1:1"), std::string::npos) << result.output;
}

// Reset while paused: the clients get the state the server went back to (t = 0) at once, with no
// step (the panel said t 0 while the picture kept the old state until a Step).
TEST(EndToEnd, ResetWhilePausedShowsTheInitialStateAtOnce) {
  std::uint16_t port = 0;
  auto server = start_server({"--scene", "seed_box", "--paused", "--allow-control"}, port);
  ASSERT_NE(port, 0) << server->output();
  client::ClientOptions options;
  options.port = port;
  options.client_name = "reset-check";
  options.reconnect.enabled = false;
  client::StreamClient client(options);
  client.start();
  ASSERT_TRUE(client.wait_for_state(client::ClientState::streaming, 10s));
  const auto next_frame = [&](std::chrono::milliseconds within) -> std::optional<double> {
    const auto deadline = std::chrono::steady_clock::now() + within;
    while (std::chrono::steady_clock::now() < deadline) {
      if (auto f = client.latest_frame()) return f->frame()->sim_time();
      std::this_thread::sleep_for(2ms);
    }
    return std::nullopt;
  };
  ASSERT_EQ(next_frame(5s), 0.0) << "the initial state first";
  for (int k = 0; k < 3; ++k) {
    const auto id = client.send_control(wire::ControlAction::Step);
    ASSERT_TRUE(client.wait_for_control_ack(id, 5s).has_value());
  }
  std::this_thread::sleep_for(200ms);
  const auto stepped = next_frame(2s);
  ASSERT_TRUE(stepped.has_value());
  EXPECT_NEAR(*stepped, 3.0 / 60, 1e-6);
  const auto id = client.send_control(wire::ControlAction::Reset);
  const auto ack = client.wait_for_control_ack(id, 5s);
  ASSERT_TRUE(ack.has_value());
  EXPECT_TRUE(ack->paused);
  const auto shown = next_frame(1s);
  ASSERT_TRUE(shown.has_value()) << "no frame after Reset while paused";
  EXPECT_EQ(*shown, 0.0);
  client.stop();
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait_exit(5s), 0);
}

// On a closed port the headless client says "Connection refused", with the address, at the first
// failed attempt (within a second), then goes on retrying; before, it said nothing for 15 s.
TEST(EndToEnd, HeadlessOnAClosedPortSaysConnectionRefusedAtOnce) {
  // A port nothing listens on: bound, its number read, closed.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  socklen_t length = sizeof address;
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const std::string endpoint = "127.0.0.1:" + std::to_string(ntohs(address.sin_port));
  ::close(fd);
  ChildProcess headless(FLUIDCAST_HEADLESS_EXE, {"--connect", endpoint, "--frames", "1", "--timeout", "3"},
                        headless_env());
  const auto said = headless.wait_for_output("Connection refused", 1000ms);
  EXPECT_TRUE(said.has_value()) << "no \"Connection refused\" within 1 s:\n" << headless.output();
  EXPECT_NE(headless.output().find(endpoint), std::string::npos) << headless.output();
  EXPECT_NE(headless.output().find("retrying"), std::string::npos) << headless.output();
  EXPECT_EQ(headless.wait_exit(30s), 4) << headless.output();
}

TEST(EndToEnd, ServerRejectsAnUnknownSceneByName) {
  const auto result = run_program(FLUIDCAST_SERVER_EXE, {"--scene", "no_such_scene", "--port", "0"}, 30s);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("no_such_scene"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace fluidcast::testing
