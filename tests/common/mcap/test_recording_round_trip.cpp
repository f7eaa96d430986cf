// A recording read back equals what was written: every frame byte-identical, in order, with its
// times; the scene survives; seeking finds the nearest frame; an unfinished file reads up to its
// last complete chunk. For every compression.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "mcap/mcap_error.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_verifier.hpp"
#include "mcap/recording_layout.hpp"
#include "mcap/recording_reader.hpp"
#include "mcap/recording_writer.hpp"
#include "test_util.hpp"

namespace fluidcast::mcap {
namespace {

using testing::make_frame;
using testing::make_scene;
using testing::scratch;

struct Written {
  std::vector<SharedBuffer> frames;
  std::vector<double> times;
  std::vector<std::int64_t> walls;
};

Written write_recording(const std::filesystem::path& path, Compression c, std::size_t frames, bool close = true) {
  RecordingOptions options;
  options.compression = c;
  options.chunk_target_bytes = 16 * 1024;  // ~5 frames of 200 particles per chunk
  Written w;
  RecordingWriter writer(path, make_scene(), options);
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = 0.25 + 0.1 * static_cast<double>(i);
    w.frames.push_back(make_frame(i, t, 200));
    w.times.push_back(t);
    w.walls.push_back(1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 16'000'000);
    writer.write_frame(w.frames.back()->bytes(), t, w.walls.back());
  }
  if (close) writer.close();
  else writer.flush();
  return w;
}

class RecordingRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RecordingRoundTrip, EveryFrameComesBackByteIdenticalWithItsTimes) {
  const auto path = scratch("round_trip.mcap");
  const Written w = write_recording(path, GetParam(), 40);
  RecordingReader reader(path);
  EXPECT_TRUE(reader.mcap().has_summary());
  EXPECT_TRUE(reader.warnings().empty()) << reader.warnings().front();
  EXPECT_EQ(reader.mcap().header().profile, "fluidcast");
  EXPECT_GT(reader.mcap().chunk_indexes().size(), 3u);
  for (const auto& c : reader.mcap().chunk_indexes()) EXPECT_EQ(c.compression, compression_name(GetParam()));
  EXPECT_EQ(reader.scene_info(), make_scene());
  ASSERT_EQ(reader.frame_count(), w.frames.size());
  EXPECT_DOUBLE_EQ(reader.start_time(), 0.25);
  EXPECT_NEAR(reader.end_time(), w.times.back(), 1e-9);
  EXPECT_EQ(reader.mcap().statistics().message_count, w.frames.size() + 1);  // + the scene
  ReplayCursor cursor(reader);
  for (std::size_t i = 0; i < w.frames.size(); ++i) {
    const auto frame = cursor.next();
    ASSERT_TRUE(frame.has_value());
    EXPECT_EQ(frame->index, i);
    const auto a = frame->message->bytes(), b = w.frames[i]->bytes();
    ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "frame " << i;
    EXPECT_NEAR(frame->sim_time, w.times[i], 1e-9);
    EXPECT_EQ(frame->wall_ns, w.walls[i]);
  }
  EXPECT_FALSE(cursor.next().has_value());

  const VerifyReport report = verify_mcap(path);
  EXPECT_TRUE(report.ok()) << report.problems.front().message;
  EXPECT_TRUE(report.closed);
  EXPECT_EQ(report.messages, w.frames.size() + 1);
}

TEST_P(RecordingRoundTrip, SchemaChannelsAndMetadataFollowTheLayout) {
  const auto path = scratch("layout.mcap");
  (void)write_recording(path, GetParam(), 3);
  McapReader reader(path);
  ASSERT_EQ(reader.schemas().size(), 1u);
  const Schema& schema = reader.schemas().begin()->second;
  EXPECT_EQ(schema.name, kMessageSchemaName);
  EXPECT_EQ(schema.encoding, kFlatbufferEncoding);
  ASSERT_GT(schema.data.size(), 8u);
  EXPECT_EQ(std::string(schema.data.begin() + 4, schema.data.begin() + 8), "BFBS");  // reflection file id
  const auto frames = reader.channel_by_topic(kFramesTopic);
  ASSERT_TRUE(frames.has_value());
  EXPECT_EQ(frames->message_encoding, kFlatbufferEncoding);
  EXPECT_EQ(frames->schema_id, schema.id);
  ASSERT_EQ(reader.metadata_indexes().size(), 1u);
  const Metadata m = reader.read_metadata(reader.metadata_indexes().front());
  EXPECT_EQ(m.name, kSceneMetadataName);
  EXPECT_EQ(m.entries.at("scene_name"), "test_helix");
  EXPECT_EQ(m.entries.at("particle_count"), "200");
}

TEST_P(RecordingRoundTrip, SeekFindsTheNearestFrame) {
  const auto path = scratch("seek.mcap");
  (void)write_recording(path, GetParam(), 20);  // times 0.25, 0.35, ..., 2.15
  RecordingReader reader(path);
  EXPECT_EQ(reader.seek(-5.0), 0u);
  EXPECT_EQ(reader.seek(0.0), 0u);
  EXPECT_EQ(reader.seek(0.29), 0u);
  EXPECT_EQ(reader.seek(0.31), 1u);
  EXPECT_EQ(reader.seek(1.26), 10u);
  EXPECT_EQ(reader.seek(100.0), 19u);
  ReplayCursor cursor(reader);
  cursor.seek(1.04);
  const auto frame = cursor.next();
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->index, 8u);
  EXPECT_NEAR(frame->sim_time, 1.05, 1e-9);
}

TEST_P(RecordingRoundTrip, UnfinishedFileReadsUpToItsLastCompleteChunk) {
  const auto full = scratch("full.mcap");
  const Written w = write_recording(full, GetParam(), 30);
  const auto bytes = testing::read_bytes(full);
  McapReader index(full);
  const auto& chunks = index.chunk_indexes();
  ASSERT_GE(chunks.size(), 4u);
  std::size_t frames_before = 0;
  for (std::size_t k = 0; k < chunks.size(); ++k) {
    // Cut in the middle of chunk k: every frame of chunks 0..k-1 must survive.
    const auto cut = scratch("cut.mcap");
    const std::uint64_t at = chunks[k].chunk_start_offset + chunks[k].chunk_length / 2;
    testing::write_bytes(cut, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(at)));
    if (k == 0) {
      EXPECT_THROW(RecordingReader{cut}, McapError);  // no complete chunk: not even the scene
    } else {
      RecordingReader reader(cut);
      EXPECT_FALSE(reader.mcap().has_summary());
      ASSERT_FALSE(reader.warnings().empty());
      ASSERT_EQ(reader.frame_count(), frames_before) << "cut in chunk " << k;
      for (std::size_t i = 0; i < reader.frame_count(); ++i) {
        const RecordedFrame frame = reader.read_frame(i);
        const auto a = frame.message->bytes(), b = w.frames[i]->bytes();
        ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "frame " << i << " differs at byte " << (std::mismatch(a.begin(), a.end(), b.begin()).first - a.begin()) << " cut in chunk " << k;
      }
      EXPECT_FALSE(verify_mcap(cut).ok());  // not closed: verify says so
    }
    for (const auto& mi : index.read_message_indexes(chunks[k]))
      if (mi.channel_id == index.channel_by_topic(kFramesTopic)->id) frames_before += mi.entries.size();
  }
}

TEST_P(RecordingRoundTrip, WriterThatNeverClosedLeavesAReadableFile) {
  const auto path = scratch("unclosed.mcap");
  // The writer's destructor closes, so copy the file while the writer is still open.
  const auto copy = scratch("unclosed_copy.mcap");
  {
    RecordingOptions options;
    options.compression = GetParam();
    options.chunk_target_bytes = 16 * 1024;
    RecordingWriter writer(path, make_scene(), options);
    for (std::size_t i = 0; i < 12; ++i) writer.write_frame(make_frame(i, 0.1 * static_cast<double>(i), 200)->bytes(), 0.1 * static_cast<double>(i), 5);
    writer.flush();
    std::filesystem::copy_file(path, copy);
  }
  RecordingReader reader(copy);
  EXPECT_FALSE(reader.mcap().has_summary());
  EXPECT_EQ(reader.frame_count(), 12u);
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, RecordingRoundTrip,
                         ::testing::Values(Compression::none, Compression::lz4, Compression::zstd),
                         testing::compression_param_name);

}  // namespace
}  // namespace fluidcast::mcap
