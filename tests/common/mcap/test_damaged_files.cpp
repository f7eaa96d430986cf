// Hostile and damaged files: clear errors naming the offset and the record, bounded memory,
// never a crash or a hang.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "mcap/mcap_error.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_verifier.hpp"
#include "mcap/recording_reader.hpp"
#include "mcap/recording_writer.hpp"
#include "test_util.hpp"

namespace fluidcast::mcap {
namespace {

using testing::make_frame;
using testing::make_scene;
using testing::read_bytes;
using testing::scratch;
using testing::write_bytes;

std::filesystem::path good_recording(Compression c, std::size_t frames = 20) {
  const auto path = scratch(std::string("good_") + std::string(c == Compression::none ? "none" : compression_name(c)) + ".mcap");
  RecordingOptions options;
  options.compression = c;
  options.chunk_target_bytes = 16 * 1024;
  RecordingWriter writer(path, make_scene(), options);
  for (std::size_t i = 0; i < frames; ++i) writer.write_frame(make_frame(i, 0.1 * static_cast<double>(i), 200)->bytes(), 0.1 * static_cast<double>(i), 7);
  writer.close();
  return path;
}

std::string error_of(const std::filesystem::path& path) {
  try {
    McapReader reader(path);
  } catch (const McapError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class DamagedChunk : public ::testing::TestWithParam<Compression> {};

TEST_P(DamagedChunk, FlippedByteIsReportedAtTheChunkOffsetAndInfoStillWorks) {
  const auto good = good_recording(GetParam());
  McapReader index(good);
  // Chunk 0 holds the /scene message alone; damage a chunk of frames in the middle.
  ASSERT_GE(index.chunk_indexes().size(), 4u);
  const ChunkIndex victim = index.chunk_indexes()[2];
  auto bytes = read_bytes(good);
  // A byte near the end of the chunk payload (inside the compressed records).
  bytes[victim.chunk_start_offset + victim.chunk_length - 20] ^= 0x5A;
  const auto bad = scratch("flipped.mcap");
  write_bytes(bad, bytes);

  const VerifyReport report = verify_mcap(bad);
  ASSERT_FALSE(report.ok());
  bool named = false;
  for (const auto& p : report.problems)
    named = named || (p.offset == victim.chunk_start_offset && contains(p.message, "Chunk at offset " + std::to_string(victim.chunk_start_offset)));
  EXPECT_TRUE(named) << report.problems.front().message;

  // info: the summary is intact, so the file still opens and the other chunks still read.
  RecordingReader reader(bad);
  EXPECT_TRUE(reader.mcap().has_summary());
  EXPECT_EQ(reader.frame_count(), 20u);
  EXPECT_NO_THROW((void)reader.read_frame(0));
  EXPECT_NO_THROW((void)reader.read_frame(19));
  bool threw = false;
  for (std::size_t i = 0; i < reader.frame_count(); ++i) {
    try {
      (void)reader.read_frame(i);
    } catch (const McapError& e) {
      threw = true;
      EXPECT_EQ(e.offset(), victim.chunk_start_offset) << e.what();
      break;
    }
  }
  EXPECT_TRUE(threw);
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, DamagedChunk,
                         ::testing::Values(Compression::none, Compression::lz4, Compression::zstd),
                         testing::compression_param_name);

TEST(DamagedFile, WrongMagicIsNamed) {
  auto bytes = read_bytes(good_recording(Compression::zstd));
  bytes[1] = 'X';
  const auto bad = scratch("magic.mcap");
  write_bytes(bad, bytes);
  EXPECT_TRUE(contains(error_of(bad), "wrong magic at offset 0")) << error_of(bad);
}

TEST(DamagedFile, TruncatedHeaderIsNamed) {
  const auto bytes = read_bytes(good_recording(Compression::zstd));
  const auto bad = scratch("short.mcap");
  write_bytes(bad, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 12));
  EXPECT_TRUE(contains(error_of(bad), "shorter than magic and header")) << error_of(bad);
  write_bytes(bad, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 25));
  EXPECT_TRUE(contains(error_of(bad), "Header record at offset 17")) << error_of(bad);
  write_bytes(bad, std::vector<std::uint8_t>());
  EXPECT_FALSE(error_of(bad).empty());
}

TEST(DamagedFile, HeaderLengthPastTheEndIsNamed) {
  auto bytes = read_bytes(good_recording(Compression::zstd));
  bytes[8 + 1 + 5] = 0x7f;  // header content length ~ 2^47
  const auto bad = scratch("header_len.mcap");
  write_bytes(bad, bytes);
  const std::string e = error_of(bad);
  EXPECT_TRUE(contains(e, "Header record at offset 17") && contains(e, "file ends at")) << e;
}

TEST(DamagedFile, ChunkLengthPastTheEndIsNamedByVerifyAndScanning) {
  const auto good = good_recording(Compression::lz4);
  McapReader index(good);
  const ChunkIndex victim = index.chunk_indexes()[2];
  auto bytes = read_bytes(good);
  bytes[victim.chunk_start_offset + 1 + 6] = 0x40;  // length field of the Chunk record
  const auto bad = scratch("chunk_len.mcap");
  write_bytes(bad, bytes);
  const VerifyReport report = verify_mcap(bad);
  ASSERT_FALSE(report.ok());
  bool named = false;
  for (const auto& p : report.problems) named = named || contains(p.message, "offset " + std::to_string(victim.chunk_start_offset));
  EXPECT_TRUE(named) << report.problems.front().message;

  // Without the summary the scanner stops there and keeps the two chunks before it.
  const auto unclosed = scratch("chunk_len_unclosed.mcap");
  write_bytes(unclosed, std::vector<std::uint8_t>(bytes.begin(), bytes.end() - 8));
  McapReader scanned(unclosed);
  EXPECT_FALSE(scanned.has_summary());
  EXPECT_EQ(scanned.chunk_indexes().size(), 2u);
  bool warned = false;
  for (const auto& w : scanned.warnings()) warned = warned || contains(w, "Chunk record at offset " + std::to_string(victim.chunk_start_offset));
  EXPECT_TRUE(warned);
}

/// A file with one chunk whose header says `declared` uncompressed bytes and whose payload is
/// `payload` compressed with `c`.
std::filesystem::path bomb_file(Compression c, std::size_t payload_zeros, std::uint64_t declared) {
  std::vector<std::uint8_t> file(kMagic.begin(), kMagic.end());
  ByteWriter w(file);
  write_record(w, Header{"fluidcast", "bomb"});
  const auto packed = compress(c, std::vector<std::uint8_t>(payload_zeros, 0), 3);
  ChunkHeader h;
  h.uncompressed_size = declared;
  h.compression = std::string(compression_name(c));
  h.compressed_size = packed.size();
  write_chunk_prefix(w, h);
  w.raw(packed);
  const auto path = scratch("bomb.mcap");
  write_bytes(path, file);
  return path;
}

TEST(DamagedFile, DecompressionBombsAreRefusedWithBoundedMemory) {
  ReaderLimits limits;
  limits.max_chunk_bytes = 8u << 20;
  for (const Compression c : {Compression::zstd, Compression::lz4}) {
    // Declares a terabyte: refused before any allocation.
    {
      McapReader reader(bomb_file(c, 1000, 1ull << 40), limits);
      ASSERT_EQ(reader.chunk_indexes().size(), 1u);
      try {
        (void)reader.read_chunk(reader.chunk_indexes()[0]);
        FAIL() << "bomb accepted";
      } catch (const McapError& e) {
        EXPECT_TRUE(contains(e.what(), "Chunk at offset " + std::to_string(reader.chunk_indexes()[0].chunk_start_offset)) && contains(e.what(), "over the limit")) << e.what();
      }
    }
    // Declares 4 KiB but holds 32 MiB of zeros: decompression stops at the declared size.
    {
      McapReader reader(bomb_file(c, 32u << 20, 4096), limits);
      try {
        (void)reader.read_chunk(reader.chunk_indexes()[0]);
        FAIL() << "bomb accepted";
      } catch (const McapError& e) {
        EXPECT_TRUE(contains(e.what(), "Chunk at offset " + std::to_string(reader.chunk_indexes()[0].chunk_start_offset))) << e.what();
      }
    }
  }
}

TEST(DamagedFile, DamagedMessageIndexFallsBackToReadingTheChunk) {
  const auto good = good_recording(Compression::zstd);
  McapReader index(good);
  const ChunkIndex chunk = index.chunk_indexes()[1];
  const std::uint64_t at = chunk.message_index_offsets.at(index.channel_by_topic("/frames")->id);
  auto bytes = read_bytes(good);
  bytes[at] = 0x42;  // no longer a Message Index record
  const auto bad = scratch("message_index.mcap");
  write_bytes(bad, bytes);
  RecordingReader reader(bad);
  ASSERT_EQ(reader.frame_count(), 20u);
  bool warned = false;
  for (const auto& w : reader.warnings()) warned = warned || contains(w, "offset " + std::to_string(at));
  EXPECT_TRUE(warned);
  for (std::size_t i = 0; i < reader.frame_count(); ++i) EXPECT_NEAR(reader.read_frame(i).sim_time, 0.1 * static_cast<double>(i), 1e-9);
}

TEST(DamagedFile, RandomByteFlipsNeverCrashOrHang) {
  const auto good = good_recording(Compression::zstd, 12);
  const auto original = read_bytes(good);
  std::mt19937 rng(1234);
  const auto bad = scratch("fuzzed.mcap");
  int opened = 0, refused = 0;
  for (int round = 0; round < 150; ++round) {
    auto bytes = original;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    if (round % 5 == 0) bytes.resize(rng() % bytes.size());
    write_bytes(bad, bytes);
    (void)verify_mcap(bad);
    try {
      RecordingReader reader(bad);
      for (std::size_t i = 0; i < reader.frame_count(); ++i) {
        try {
          (void)reader.read_frame(i);
        } catch (const McapError&) {
        }
      }
      ++opened;
    } catch (const McapError&) {
      ++refused;
    }
  }
  EXPECT_EQ(opened + refused, 150);
  EXPECT_GT(opened, 0);
}

}  // namespace
}  // namespace fluidcast::mcap
