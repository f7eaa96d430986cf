// The headless program as a real process: PNGs and JSON lines for synthetic frames, and clear
// failures for unusable input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace {

int run(const std::string& arguments) {
  const std::string command = std::string(FLUIDCAST_HEADLESS) + " " + arguments + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(HeadlessProgram, WritesPngsStatsAndMeshesForSyntheticFrames) {
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-output" / "headless";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run("--synthetic 30 --frames 4 --every 2 --width 160 --height 120 --grid 32 --png-dir " + dir.string() +
                " --stats-json " + (dir / "stats.jsonl").string() + " --mesh-out " + (dir / "mesh").string()),
            0);
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_000000.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_000002.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "frame_000001.png"));
  EXPECT_GT(std::filesystem::file_size(dir / "frame_000000.png"), 1000u);
  EXPECT_TRUE(std::filesystem::exists(dir / "mesh" / "mesh_000002.ply"));
  std::ifstream stats(dir / "stats.jsonl");
  std::string line;
  int lines = 0;
  while (std::getline(stats, line)) {
    // Frames 0 and 2 of the four, the others not drawn.
    EXPECT_NE(line.find("\"frame\":" + std::to_string(2 * lines) + ","), std::string::npos) << line;
    EXPECT_NE(line.find("\"triangles\":"), std::string::npos);
    EXPECT_NE(line.find("\"drawn_triangles\":"), std::string::npos);
    EXPECT_TRUE(line.find("\"occlusion_culled\":true") != std::string::npos ||
                line.find("\"occlusion_culled\":false") != std::string::npos)
        << line;
    ++lines;
  }
  EXPECT_EQ(lines, 2);
}

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(HeadlessProgram, BothFieldPassesWriteTheSameImagesAndMeshes) {
  const auto root = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-output" / "headless-field-pass";
  std::filesystem::remove_all(root);
  for (const char* pass : {"cpu", "compute"}) {
    const auto dir = root / pass;
    // The geometry stage in both: the compute stage needs the CPU field pass.
    ASSERT_EQ(run(std::string("--synthetic 30 --frames 2 --width 160 --height 120 --grid 32 --marching-cubes geometry --field-pass ") + pass +
                  " --png-dir " + dir.string() + " --mesh-out " + (dir / "mesh").string()),
              0)
        << pass;
  }
  for (const char* file : {"frame_000001.png", "mesh/mesh_000001.ply"}) {
    const std::string cpu = file_bytes(root / "cpu" / file);
    EXPECT_GT(cpu.size(), 1000u) << file;
    EXPECT_EQ(file_bytes(root / "compute" / file), cpu) << file;
  }
}

// --renderer picks the surface; the stats say which one drew; screen-space has no triangles to
// write as meshes.
TEST(HeadlessProgram, RendererChoiceIsHonouredAndReported) {
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-output" / "headless-renderer";
  std::filesystem::remove_all(dir);
  const auto renderer_of = [&](const std::string& name, const std::string& args) {
    EXPECT_EQ(run(args + " --frames 1 --width 160 --height 120 --grid 32 --png-dir " + (dir / name).string() +
                  " --stats-json " + (dir / (name + ".jsonl")).string()),
              0)
        << args;
    std::ifstream stats(dir / (name + ".jsonl"));
    std::string line;
    std::getline(stats, line);
    const auto at = line.find("\"renderer\":\"");
    return at == std::string::npos ? std::string("?") : line.substr(at + 12, line.find('"', at + 12) - at - 12);
  };
  EXPECT_EQ(renderer_of("default", "--synthetic 30"), "metaballs");
  EXPECT_EQ(renderer_of("screen", "--synthetic 30 --renderer screen-space"), "screen-space");
  // auto tries each renderer once (metaballs first), then keeps the cheaper.
  EXPECT_EQ(run("--synthetic 30 --renderer auto --frames 4 --width 160 --height 120 --grid 32 --stats-json " +
                (dir / "auto.jsonl").string()),
            0);
  std::ifstream stats(dir / "auto.jsonl");
  std::vector<std::string> lines;
  for (std::string line; std::getline(stats, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NE(lines[0].find("\"renderer\":\"metaballs\""), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("\"renderer\":\"screen-space\""), std::string::npos) << lines[1];
  EXPECT_GT(std::filesystem::file_size(dir / "screen" / "frame_000000.png"), 1000u);
  EXPECT_EQ(run("--synthetic 30 --renderer screen-space --mesh-out " + (dir / "mesh").string()), 2);
  EXPECT_NE(run("--synthetic 30 --renderer raytraced"), 0);
  EXPECT_NE(run("--synthetic 30 --renderer screen-space --depth-filter gaussian"), 0);
}

// A ball radius too small to draw (#32: render.particle_radius 1e-5 drew an empty box in silence)
// is warned about with the smallest radius that draws; at that radius the warning is gone and
// the metaballs have triangles.
TEST(HeadlessProgram, WarnsOfABallRadiusTooSmallToDrawAndNamesTheSmallestThatDraws) {
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-output" / "headless-radius";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto log_of = [&](const std::string& name, const std::string& args) {
    const std::string command = std::string(FLUIDCAST_HEADLESS) + " --frames 1 --width 320 --height 240 --grid 32 " +
                                args + " --stats-json " + (dir / (name + ".jsonl")).string() + " > " +
                                (dir / (name + ".log")).string() + " 2>&1";
    const int status = std::system(command.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
    return file_bytes(dir / (name + ".log"));
  };
  const auto smallest_in = [](const std::string& log, const std::string& marker) {
    const auto at = log.find(marker);
    return at == std::string::npos ? 0.0 : std::stod(log.substr(at + marker.size()));
  };
  const auto triangles_in = [&](const std::string& name) {
    const std::string line = file_bytes(dir / (name + ".jsonl"));
    const auto at = line.find("\"triangles\":");
    return at == std::string::npos ? -1L : std::stol(line.substr(at + 12));
  };
  const std::string tiny = log_of("tiny", "--synthetic 30 --synthetic-radius 0.00001");
  EXPECT_NE(tiny.find("too small for the metaball renderer at grid 32"), std::string::npos) << tiny;
  // A lone ball shows as at least 8 triangles: at most a ball that sits on a lattice point shows.
  const long tiny_triangles = triangles_in("tiny");
  EXPECT_LT(tiny_triangles, 30 * 8) << "the warning is about a picture missing balls";
  const double smallest = smallest_in(tiny, "the smallest radius that always draws is ");
  ASSERT_GT(smallest, 0.0) << tiny;
  const std::string enough = log_of("enough", "--synthetic 30 --synthetic-radius " + std::to_string(smallest * 1.01));
  EXPECT_EQ(enough.find("too small"), std::string::npos) << enough;
  EXPECT_GT(triangles_in("enough"), 10 * std::max(tiny_triangles, 8L));

  const std::string tiny_ss = log_of("tiny-ss", "--synthetic 30 --synthetic-radius 0.00001 --renderer screen-space");
  EXPECT_NE(tiny_ss.find("too small for the screen-space renderer at 240 pixels high"), std::string::npos) << tiny_ss;
  const double smallest_ss = smallest_in(tiny_ss, "the smallest radius that draws here is ");
  ASSERT_GT(smallest_ss, 0.0) << tiny_ss;
  const std::string enough_ss = log_of(
      "enough-ss", "--synthetic 30 --renderer screen-space --synthetic-radius " + std::to_string(smallest_ss * 1.01));
  EXPECT_EQ(enough_ss.find("too small"), std::string::npos) << enough_ss;
}

TEST(HeadlessProgram, FailsClearlyWithoutAFrameSourceOrWithBadFlags) {
  EXPECT_NE(run("--frames 1"), 0);
  EXPECT_NE(run("--synthetic 10 --grid 0"), 0);
  EXPECT_NE(run("--synthetic 10 --pipeline fastest"), 0);
  EXPECT_NE(run("--synthetic 10 --field-pass gpu"), 0);
  EXPECT_NE(run("--synthetic 10 --png-dir /proc/forbidden/dir"), 0);
}

TEST(HeadlessProgram, VideoWithoutFfmpegFailsBeforeRendering) {
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-output" / "headless-no-ffmpeg";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "empty-path");
  // A PATH with no ffmpeg on it: the program stops with exit 2 before it renders a frame.
  const std::string command = "PATH=" + (dir / "empty-path").string() + " " + FLUIDCAST_HEADLESS +
                              " --synthetic 30 --frames 3 --width 160 --height 120 --grid 32 --png-dir " +
                              (dir / "png").string() + " --video " + (dir / "run.mp4").string() + " > " +
                              (dir / "log.txt").string() + " 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "png" / "frame_000000.png")) << "it rendered first";
  EXPECT_NE(file_bytes(dir / "log.txt").find("needs ffmpeg, which is not on PATH"), std::string::npos)
      << file_bytes(dir / "log.txt");
}

}  // namespace
