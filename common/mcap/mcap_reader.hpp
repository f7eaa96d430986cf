#pragma once
/// Reads MCAP files written by McapWriter or any conforming writer, treating every byte as
/// untrusted: lengths and offsets are checked against the file size, allocations and
/// decompressed sizes are capped, chunk and summary CRCs are verified. With a valid footer the
/// summary is read directly (seek by time without scanning); without one (a killed writer) the
/// data section is scanned and indexed up to the last complete record.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mcap/random_access_file.hpp"
#include "mcap/records.hpp"

namespace fluidcast::mcap {

/// Caps applied to untrusted files.
struct ReaderLimits {
  /// Largest record (other than a chunk's payload) read into memory.
  std::uint64_t max_record_bytes = 64u << 20;
  /// Largest chunk, compressed or uncompressed, a reader will hold.
  std::uint64_t max_chunk_bytes = 1u << 30;
};

/// One message inside a loaded chunk; `data` points into LoadedChunk::records.
struct ChunkMessage {
  MessageHeader header;
  /// Offset of the Message record inside the uncompressed chunk records.
  std::uint64_t record_offset = 0;
  std::span<const std::uint8_t> data;
};

/// A chunk read, decompressed, CRC-checked and parsed. Move-only (spans point into records).
struct LoadedChunk {
  std::uint64_t file_offset = 0;
  ChunkHeader header;
  std::vector<std::uint8_t> records;
  std::vector<ChunkMessage> messages;
  LoadedChunk() = default;
  LoadedChunk(LoadedChunk&&) = default;
  LoadedChunk& operator=(LoadedChunk&&) = default;
  LoadedChunk(const LoadedChunk&) = delete;
  LoadedChunk& operator=(const LoadedChunk&) = delete;
};

/// An open MCAP file and its index (from the summary or rebuilt by scanning).
class McapReader {
 public:
  /// Opens and indexes `path`. Throws McapError for a file that is not MCAP at all (short,
  /// wrong magic, no header); a damaged or unfinished tail only adds warnings().
  explicit McapReader(const std::filesystem::path& path, ReaderLimits limits = {});

  [[nodiscard]] const Header& header() const { return header_; }
  /// True when a valid footer and summary were found (the file was closed properly).
  [[nodiscard]] bool has_summary() const { return has_summary_; }
  /// Why the summary was not used, where scanning stopped, anything else odd but survivable.
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }
  [[nodiscard]] std::uint64_t file_size() const { return file_.size(); }
  [[nodiscard]] const std::filesystem::path& path() const { return file_.path(); }

  [[nodiscard]] const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  [[nodiscard]] const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  /// Chunks in file order.
  [[nodiscard]] const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  [[nodiscard]] const std::vector<MetadataIndex>& metadata_indexes() const { return metadata_indexes_; }
  /// From the summary, or counted from message indexes when scanning.
  [[nodiscard]] const Statistics& statistics() const { return statistics_; }
  /// The channel with this topic, if any.
  [[nodiscard]] std::optional<Channel> channel_by_topic(std::string_view topic) const;

  /// Reads the Metadata record an index points at.
  [[nodiscard]] Metadata read_metadata(const MetadataIndex& index) const;
  /// Reads, decompresses, CRC-checks and parses one chunk. Errors name the chunk's offset.
  [[nodiscard]] LoadedChunk read_chunk(const ChunkIndex& index) const;
  /// Reads the message index records of one chunk (empty when it has none).
  [[nodiscard]] std::vector<MessageIndex> read_message_indexes(const ChunkIndex& index) const;

  [[nodiscard]] const ReaderLimits& limits() const { return limits_; }
  [[nodiscard]] const RandomAccessFile& file() const { return file_; }

 private:
  void read_header();
  bool read_summary();
  void scan_data_section();
  void note_schema_or_channel(std::uint8_t opcode, ByteReader& content);

  RandomAccessFile file_;
  ReaderLimits limits_;
  Header header_;
  std::uint64_t data_start_ = 0;
  bool has_summary_ = false;
  std::vector<std::string> warnings_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  Statistics statistics_;
};

}  // namespace fluidcast::mcap
