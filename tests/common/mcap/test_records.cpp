// Every summary record survives serialise -> parse unchanged; lying lengths are rejected.
#include <gtest/gtest.h>

#include "mcap/compression.hpp"
#include "mcap/mcap_error.hpp"
#include "mcap/records.hpp"

namespace fluidcast::mcap {
namespace {

ByteReader content_of(const std::vector<std::uint8_t>& bytes, std::uint8_t opcode) {
  EXPECT_EQ(bytes.at(0), opcode);
  std::uint64_t length = 0;
  for (int i = 0; i < 8; ++i) length |= static_cast<std::uint64_t>(bytes[1 + static_cast<std::size_t>(i)]) << (8 * i);
  EXPECT_EQ(length, bytes.size() - kRecordPrefixBytes);
  return ByteReader(std::span<const std::uint8_t>(bytes).subspan(kRecordPrefixBytes), kRecordPrefixBytes, "test");
}

TEST(McapRecords, ChunkIndexRoundTrip) {
  ChunkIndex c;
  c.message_start_time = 5;
  c.message_end_time = 1ull << 40;
  c.chunk_start_offset = 1234;
  c.chunk_length = 99;
  c.message_index_offsets = {{0, 2000}, {7, 3000}};
  c.message_index_length = 77;
  c.compression = "zstd";
  c.compressed_size = 50;
  c.uncompressed_size = 500;
  std::vector<std::uint8_t> bytes;
  ByteWriter w(bytes);
  write_record(w, c);
  ByteReader r = content_of(bytes, static_cast<std::uint8_t>(Opcode::chunk_index));
  const ChunkIndex back = parse_chunk_index(r);
  EXPECT_EQ(back.message_start_time, c.message_start_time);
  EXPECT_EQ(back.message_end_time, c.message_end_time);
  EXPECT_EQ(back.chunk_start_offset, c.chunk_start_offset);
  EXPECT_EQ(back.chunk_length, c.chunk_length);
  EXPECT_EQ(back.message_index_offsets, c.message_index_offsets);
  EXPECT_EQ(back.message_index_length, c.message_index_length);
  EXPECT_EQ(back.compression, c.compression);
  EXPECT_EQ(back.compressed_size, c.compressed_size);
  EXPECT_EQ(back.uncompressed_size, c.uncompressed_size);
}

TEST(McapRecords, StatisticsAndChannelRoundTrip) {
  Statistics s;
  s.message_count = 42;
  s.schema_count = 1;
  s.channel_count = 2;
  s.metadata_count = 1;
  s.chunk_count = 3;
  s.message_start_time = 10;
  s.message_end_time = 20;
  s.channel_message_counts = {{0, 1}, {1, 41}};
  Channel ch{3, 1, "/frames", "flatbuffer", {{"k", "v"}, {"size_prefix", "none"}}};
  std::vector<std::uint8_t> a, b;
  ByteWriter wa(a), wb(b);
  write_record(wa, s);
  write_record(wb, ch);
  ByteReader ra = content_of(a, static_cast<std::uint8_t>(Opcode::statistics));
  ByteReader rb = content_of(b, static_cast<std::uint8_t>(Opcode::channel));
  const Statistics s2 = parse_statistics(ra);
  const Channel ch2 = parse_channel(rb);
  EXPECT_EQ(s2.message_count, 42u);
  EXPECT_EQ(s2.chunk_count, 3u);
  EXPECT_EQ(s2.channel_message_counts, s.channel_message_counts);
  EXPECT_EQ(ch2.topic, "/frames");
  EXPECT_EQ(ch2.metadata, ch.metadata);
  EXPECT_EQ(ch2.schema_id, 1);
}

TEST(McapRecords, StringLongerThanRecordIsRejectedWithOffset) {
  std::vector<std::uint8_t> bytes;
  ByteWriter w(bytes);
  w.u32(1000);  // claims 1000 bytes, has 3
  w.raw(std::vector<std::uint8_t>{'a', 'b', 'c'});
  ByteReader r(bytes, 500, "Header");
  try {
    (void)r.string("profile");
    FAIL() << "no error";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("Header record, field profile"), std::string::npos) << e.what();
    EXPECT_EQ(e.offset(), 504u);
  }
}

TEST(McapCompression, Crc32MatchesTheStandardCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}), 0xCBF43926u);
}

TEST(McapCompression, RoundTripsAndRejectsWrongDeclaredSize) {
  std::vector<std::uint8_t> data(100000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>((i * 7) % 13);
  for (const Compression c : {Compression::lz4, Compression::zstd}) {
    const auto packed = compress(c, data, 1);
    EXPECT_LT(packed.size(), data.size() / 4);
    EXPECT_EQ(decompress(compression_name(c), packed, data.size()), data);
    EXPECT_THROW((void)decompress(compression_name(c), packed, data.size() - 1), McapError);
    EXPECT_THROW((void)decompress(compression_name(c), packed, data.size() + 1), McapError);
  }
  EXPECT_THROW((void)decompress("brotli", data, data.size()), McapError);
}

}  // namespace
}  // namespace fluidcast::mcap
