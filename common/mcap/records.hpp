#pragma once
/// The MCAP records fluidcast writes and reads, as plain structs, with their serialisation.
/// Layout from the MCAP format specification, major version 0 (mcap.dev/spec): every record is
/// <opcode u8><content length u64><content>; integers little-endian; strings and byte arrays
/// uint32-length-prefixed (Chunk records and Attachment data use uint64); maps and arrays carry a
/// uint32 byte-length prefix. Written from the specification; see docs/recording-format.md.

#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mcap/byte_reader.hpp"
#include "mcap/byte_writer.hpp"

namespace fluidcast::mcap {

/// The 8 bytes at the start and the end of every MCAP file: 0x89 "MCAP" '0' "\r\n".
inline constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
/// Opcode byte + uint64 content length.
inline constexpr std::uint64_t kRecordPrefixBytes = 9;
/// Footer record including its prefix: opcode, length, summary_start, summary_offset_start, crc.
inline constexpr std::uint64_t kFooterRecordBytes = kRecordPrefixBytes + 20;

/// Record opcodes of the specification.
enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

/// Record name for messages ("Chunk", "Message Index", or "opcode 0x42").
[[nodiscard]] std::string opcode_name(std::uint8_t opcode);

/// First record of a file: which profile (fluidcast) and which library wrote it.
struct Header {
  std::string profile;
  std::string library;
};

/// Last record: where the summary and summary offset sections start (0 = absent).
struct Footer {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  /// CRC-32 from the summary start through footer.summary_offset_start (0 = not computed).
  std::uint32_t summary_crc = 0;
};

/// How messages of a channel are encoded: name, encoding ("flatbuffer") and the schema bytes.
struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::vector<std::uint8_t> data;
};

/// A stream of messages: topic, message encoding and the schema they follow.
struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

/// The fixed fields of a Message record; the message data is the rest of the record.
struct MessageHeader {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
};
inline constexpr std::uint64_t kMessageHeaderBytes = 2 + 4 + 8 + 8;

/// The fixed fields of a Chunk record; `compressed_size` bytes of records follow.
struct ChunkHeader {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  /// CRC-32 of the uncompressed records (0 = not computed).
  std::uint32_t uncompressed_crc = 0;
  /// "" (none), "zstd" or "lz4" (LZ4 frame format).
  std::string compression;
  std::uint64_t compressed_size = 0;
};

/// After each chunk, one per channel: (log time, offset of the Message record inside the
/// uncompressed chunk records).
struct MessageIndex {
  std::uint16_t channel_id = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> entries;
};

/// Summary record locating one chunk and its message indexes.
struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  /// File offset of the Chunk record's opcode.
  std::uint64_t chunk_start_offset = 0;
  /// Whole Chunk record, opcode and length included.
  std::uint64_t chunk_length = 0;
  /// Channel id -> file offset of that channel's Message Index record.
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  /// All Message Index records after the chunk, prefixes included.
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

/// Named string key/value pairs (fluidcast: the scene description).
struct Metadata {
  std::string name;
  std::map<std::string, std::string> entries;
};

/// Summary record locating one Metadata record.
struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};

/// Counts and time range of the whole file.
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

/// Summary Offset record: where the group of records with one opcode lies in the summary.
struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

/// Serialise one record, prefix included, appending to `w`.
void write_record(ByteWriter& w, const Header& r);
void write_record(ByteWriter& w, const Footer& r);
void write_record(ByteWriter& w, const Schema& r);
void write_record(ByteWriter& w, const Channel& r);
void write_message_record(ByteWriter& w, const MessageHeader& r, std::span<const std::uint8_t> data);
void write_record(ByteWriter& w, const MessageIndex& r);
void write_record(ByteWriter& w, const ChunkIndex& r);
void write_record(ByteWriter& w, const Metadata& r);
void write_record(ByteWriter& w, const MetadataIndex& r);
void write_record(ByteWriter& w, const Statistics& r);
void write_record(ByteWriter& w, const SummaryOffset& r);
void write_data_end(ByteWriter& w, std::uint32_t data_section_crc);
/// The Chunk record prefix and fixed fields; the caller appends `compressed_size` bytes.
void write_chunk_prefix(ByteWriter& w, const ChunkHeader& r);
/// Bytes of write_chunk_prefix() for this header.
[[nodiscard]] std::uint64_t chunk_prefix_bytes(const ChunkHeader& r);

/// Parse one record's content (without its prefix). Throw McapError on any short or lying field.
[[nodiscard]] Header parse_header(ByteReader& r);
[[nodiscard]] Footer parse_footer(ByteReader& r);
[[nodiscard]] Schema parse_schema(ByteReader& r);
[[nodiscard]] Channel parse_channel(ByteReader& r);
[[nodiscard]] MessageHeader parse_message_header(ByteReader& r);
[[nodiscard]] ChunkHeader parse_chunk_header(ByteReader& r);
[[nodiscard]] MessageIndex parse_message_index(ByteReader& r);
[[nodiscard]] ChunkIndex parse_chunk_index(ByteReader& r);
[[nodiscard]] Metadata parse_metadata(ByteReader& r);
[[nodiscard]] MetadataIndex parse_metadata_index(ByteReader& r);
[[nodiscard]] Statistics parse_statistics(ByteReader& r);
[[nodiscard]] SummaryOffset parse_summary_offset(ByteReader& r);

}  // namespace fluidcast::mcap
