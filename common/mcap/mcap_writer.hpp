#pragma once
/// Writes MCAP files (mcap.dev/spec, major version 0): header, schemas and channels up front,
/// messages in chunks (CRC-32, optional zstd/lz4) each followed by its message indexes, and at
/// close a data-end record, the summary (schemas, channels, statistics, metadata indexes, chunk
/// indexes), summary offsets and the footer. Crash-safe: every finished chunk goes to the OS with
/// one write() before the next begins, so a killed writer leaves a file that is readable up to
/// its last complete chunk (McapReader scans it; `fluidcast-rec recover` re-indexes it).

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "mcap/compression.hpp"
#include "mcap/records.hpp"

namespace fluidcast::mcap {

/// Settings of one McapWriter.
struct WriterOptions {
  std::string profile = "fluidcast";
  std::string library = "fluidcast-mcap 0.1";
  Compression compression = Compression::zstd;
  /// A chunk is finished once its uncompressed records reach this size.
  std::uint64_t chunk_target_bytes = 4u << 20;
  /// zstd level (1 = fastest) or lz4 level (0 = fast default).
  int compression_level = 1;
  /// fdatasync() after every chunk (survives power loss, not only a killed process).
  bool sync_each_chunk = false;
};

/// What a writer has written so far.
struct WriterStats {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  /// Bytes in the file so far.
  std::uint64_t file_bytes = 0;
  /// Message records before compression.
  std::uint64_t uncompressed_chunk_bytes = 0;
  /// Chunk payloads after compression.
  std::uint64_t compressed_chunk_bytes = 0;
};

/// Writes one MCAP file. Not thread-safe; a FrameRecorder gives it a thread of its own.
class McapWriter {
 public:
  /// Creates (truncates) `path` and writes the magic and header. Throws McapError on I/O errors.
  McapWriter(const std::filesystem::path& path, WriterOptions options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Registers a schema (written immediately, before any chunk) and returns its id (1, 2, ...).
  std::uint16_t add_schema(std::string name, std::string encoding, std::span<const std::uint8_t> data);
  /// Registers a channel and returns its id (0, 1, ...).
  std::uint16_t add_channel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                            std::map<std::string, std::string> metadata = {});
  /// Writes a Metadata record now (outside chunks) and indexes it in the summary.
  void add_metadata(const Metadata& metadata);
  /// Adds a message to the open chunk; finishes the chunk when it reaches the target size.
  void write_message(const MessageHeader& header, std::span<const std::uint8_t> data);
  /// Finishes the open chunk (if it holds messages) and hands it to the OS.
  void flush();
  /// Finishes the last chunk and writes data end, summary, summary offsets, footer and magic.
  /// Idempotent; the destructor calls it (swallowing errors) if the caller did not.
  void close();

  [[nodiscard]] const WriterStats& stats() const { return stats_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  void write_out(std::span<const std::uint8_t> bytes);
  void finish_chunk();
  void write_summary();

  std::filesystem::path path_;
  WriterOptions options_;
  int fd_ = -1;
  bool closed_ = false;
  std::uint32_t data_crc_ = 0;
  WriterStats stats_;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics statistics_;
  bool any_message_ = false;

  // The open chunk.
  std::vector<std::uint8_t> chunk_records_;
  std::map<std::uint16_t, MessageIndex> chunk_message_indexes_;
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
};

}  // namespace fluidcast::mcap
