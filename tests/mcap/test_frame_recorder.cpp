// FrameRecorder: lossless, in order, byte-identical; back-pressure blocks and is reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "mcap/mcap_error.hpp"
#include "mcap/recording_reader.hpp"
#include "recording/frame_recorder.hpp"

namespace fluidcast {
namespace {

std::filesystem::path scratch(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-scratch" / (std::string(info->test_suite_name()) + "_" + info->name());
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / name);
  return dir / name;
}

SharedBuffer frame(std::uint64_t sequence, std::size_t n) {
  std::vector<wire::Particle> particles(n);
  for (std::size_t i = 0; i < n; ++i)
    particles[i] = wire::Particle(std::sin(static_cast<float>(i + sequence)), static_cast<float>(i) * 1e-4f, static_cast<float>(sequence), 0.01f);
  return encode_frame(FrameHeader{sequence, static_cast<double>(sequence) / 60.0, 0}, particles);
}

TEST(FrameRecorder, RecordsEveryFrameInOrderByteIdentical) {
  const auto path = scratch("recorder.mcap");
  SceneInfoData scene;
  scene.scene_name = "recorder_test";
  // An obstacle (a tetrahedron): replays draw what the live scene drew.
  scene.obstacles.push_back({{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}});
  std::vector<SharedBuffer> sent;
  {
    RecorderOptions options;
    options.chunk_target_bytes = 32 * 1024;
    FrameRecorder recorder(path, scene, options);
    for (std::uint64_t i = 0; i < 60; ++i) {
      sent.push_back(frame(i, 500));
      (void)recorder.push(sent.back(), static_cast<double>(i) / 60.0, 1000 + static_cast<std::int64_t>(i));
    }
    recorder.close();
    const RecorderStats s = recorder.stats();
    EXPECT_EQ(s.frames_pushed, 60u);
    EXPECT_EQ(s.frames_written, 60u);
    EXPECT_GT(s.chunks, 2u);
    EXPECT_EQ(s.file_bytes, std::filesystem::file_size(path));
    EXPECT_TRUE(s.error.empty());
    EXPECT_THROW((void)recorder.push(sent.front(), 0, 0), mcap::McapError);
  }
  mcap::RecordingReader reader(path);
  EXPECT_EQ(reader.scene_info().scene_name, "recorder_test");
  EXPECT_EQ(reader.scene_info().obstacles, scene.obstacles);
  ASSERT_EQ(reader.frame_count(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const auto f = reader.read_frame(i);
    const auto a = f.message->bytes(), b = sent[i]->bytes();
    ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << i;
    EXPECT_EQ(f.wall_ns, 1000 + static_cast<std::int64_t>(i));
    EXPECT_NEAR(f.sim_time, static_cast<double>(i) / 60.0, 1e-9);
  }
}

TEST(FrameRecorder, FullQueueBlocksThePusherInsteadOfDroppingFrames) {
  const auto path = scratch("pressure.mcap");
  RecorderOptions options;
  options.queue_frames = 1;
  options.compression = mcap::Compression::zstd;
  options.compression_level = 9;  // a slow "disk": the writer thread is far slower than push()
  options.chunk_target_bytes = 1;  // every frame is its own chunk
  FrameRecorder recorder(path, SceneInfoData{}, options);
  const auto big = frame(1, 20000);
  std::chrono::nanoseconds waited{0};
  for (int i = 0; i < 12; ++i) waited += recorder.push(big, i * 0.1, 0);
  recorder.close();
  const RecorderStats s = recorder.stats();
  EXPECT_EQ(s.frames_written, 12u);  // lossless
  EXPECT_GT(s.pushes_waited, 0u);
  EXPECT_EQ(s.total_wait, waited);  // what push() returned is what the stats say
  EXPECT_LE(s.queue_high_water, 1u);
  EXPECT_EQ(mcap::RecordingReader(path).frame_count(), 12u);
}

TEST(FrameRecorder, UnwritablePathIsANamedError) {
  try {
    FrameRecorder recorder("/nonexistent-dir/x.mcap", SceneInfoData{});
    FAIL() << "no error";
  } catch (const mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos);
  }
}

}  // namespace
}  // namespace fluidcast
