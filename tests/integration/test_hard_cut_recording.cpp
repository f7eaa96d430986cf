// Hard case: a replay of a recording cut in the middle of a chunk (a full disk, a killed
// copy). The reader must hand back every frame of every complete chunk, byte for byte, say why
// it stopped, and end the replay cleanly: no crash, no hang, no half frame.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mcap/mcap_reader.hpp"
#include "mcap/recording_layout.hpp"
#include "mcap/recording_reader.hpp"
#include "mcap/recording_writer.hpp"
#include "protocol/messages.hpp"
#include "scene/scene.hpp"
#include "sph/solver.hpp"

namespace fluidcast {
namespace {

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::path(FLUIDCAST_BINARY_DIR) / "test-scratch" / "HardCutRecording";
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::vector<char> read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_prefix(const std::filesystem::path& p, const std::vector<char>& bytes, std::size_t length) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(length));
}

/// Real frames: a small dam break stepped by the solver, encoded as the live source does.
std::vector<SharedBuffer> solver_frames(const scene::Scene& s, int count) {
  sph::Solver solver(s, 1);
  std::vector<SharedBuffer> frames;
  for (int f = 0; f < count; ++f) {
    solver.advance_frame();
    ParticleView view;
    view.x = solver.x(), view.y = solver.y(), view.z = solver.z();
    view.radius = s.particle_spacing;
    frames.push_back(encode_frame({static_cast<std::uint64_t>(f), solver.time(), 1}, view));
  }
  return frames;
}

class HardCutRecording : public ::testing::TestWithParam<mcap::Compression> {};

TEST_P(HardCutRecording, ReplayOfARecordingCutMidChunkReturnsEveryCompleteChunk) {
  scene::Scene s = scene::load_scene("dam_break");
  s.particle_spacing = 0.04f;  // 250 particles, 4 kB frames
  const auto frames = solver_frames(s, 24);
  const auto name = std::string(mcap::compression_name(GetParam()).empty() ? "none" : mcap::compression_name(GetParam()));
  const auto whole = scratch("whole_" + name + ".mcap");
  {
    mcap::RecordingOptions options;
    options.compression = GetParam();
    options.chunk_target_bytes = 12 * 1024;  // a few frames per chunk
    mcap::RecordingWriter writer(whole, scene::scene_info(s, frames.front()->size()), options);
    for (std::size_t f = 0; f < frames.size(); ++f)
      writer.write_frame(frames[f]->bytes(), static_cast<double>(f + 1) / s.frame_rate, 1);
    writer.close();
  }
  const mcap::McapReader index(whole);
  const auto& chunks = index.chunk_indexes();
  ASSERT_GE(chunks.size(), 3u) << "the recording must span several chunks";
  const auto bytes = read_all(whole);

  for (std::size_t cut_chunk = 1; cut_chunk < chunks.size(); ++cut_chunk) {
    const auto& victim = chunks[cut_chunk];
    const std::size_t cut_at = victim.chunk_start_offset + victim.chunk_length / 2;
    const auto cut = scratch("cut_" + name + "_" + std::to_string(cut_chunk) + ".mcap");
    write_prefix(cut, bytes, cut_at);
    SCOPED_TRACE("cut at byte " + std::to_string(cut_at) + " inside chunk " + std::to_string(cut_chunk));

    // Frames in the complete chunks before the cut: their log times come before the victim's
    // first (chunk 0 holds the /scene message alone, so a cut in chunk 1 leaves no frame).
    std::size_t complete = 0;
    for (std::size_t f = 0; f < frames.size(); ++f)
      if (mcap::sim_time_to_ns(static_cast<double>(f + 1) / s.frame_rate) < victim.message_start_time) ++complete;
    ASSERT_EQ(complete > 0, cut_chunk > 1);

    mcap::RecordingReader reader(cut);
    EXPECT_FALSE(reader.mcap().has_summary());
    EXPECT_FALSE(reader.mcap().warnings().empty()) << "the reader must say where the file stops";
    EXPECT_EQ(reader.scene_info().scene_name, s.name) << "the scene survives any cut after its chunk";
    ASSERT_EQ(reader.frame_count(), complete);
    mcap::ReplayCursor cursor(reader);
    std::size_t replayed = 0;
    while (auto frame = cursor.next()) {
      ASSERT_LT(replayed, frames.size());
      const auto got = frame->message->bytes();
      const auto sent = frames[replayed]->bytes();
      EXPECT_TRUE(std::equal(got.begin(), got.end(), sent.begin(), sent.end())) << "frame " << replayed;
      ++replayed;
    }
    EXPECT_EQ(replayed, complete);
    EXPECT_TRUE(cursor.at_end());
    // Past the end: a clear error naming the recording, not a crash.
    try {
      (void)reader.read_frame(complete);
      ADD_FAILURE() << "reading past the last complete frame must throw";
    } catch (const mcap::McapError& e) {
      EXPECT_NE(std::string(e.what()).find(cut.string()), std::string::npos) << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, HardCutRecording,
                         ::testing::Values(mcap::Compression::none, mcap::Compression::lz4, mcap::Compression::zstd),
                         [](const ::testing::TestParamInfo<mcap::Compression>& p) {
                           return p.param == mcap::Compression::none ? std::string("none")
                                                                      : std::string(mcap::compression_name(p.param));
                         });

}  // namespace
}  // namespace fluidcast
