#include "mcap/mcap_verifier.hpp"

#include <map>
#include <optional>

#include <fmt/format.h>

#include "mcap/compression.hpp"
#include "mcap/mcap_error.hpp"

namespace fluidcast::mcap {

namespace {

std::uint64_t read_u64(std::span<const std::uint8_t> b) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[i]) << (8 * i);
  return v;
}

}  // namespace

VerifyReport verify_mcap(const std::filesystem::path& path, ReaderLimits limits) {
  VerifyReport report;
  std::optional<McapReader> reader;
  try {
    reader.emplace(path, limits);
  } catch (const McapError& e) {
    report.problems.push_back({e.offset(), e.what()});
    return report;
  }
  report.closed = reader->has_summary();
  for (const auto& w : reader->warnings()) report.problems.push_back({McapError::kNoOffset, w});

  const RandomAccessFile& file = reader->file();
  const std::uint64_t size = file.size();
  std::uint32_t crc = 0;
  std::vector<std::uint8_t> record;
  std::uint64_t offset = 0;
  std::vector<ChunkIndex> scanned;
  std::map<std::uint64_t, MessageHeader> last_chunk_messages;  // record offset -> header
  bool last_chunk_loaded = false;
  try {
    file.read_into(0, kMagic.size(), "magic", kMagic.size(), record);
    crc = crc32(record, crc);
    offset = kMagic.size();
    while (offset < size && size - offset >= kRecordPrefixBytes) {
      file.read_into(offset, kRecordPrefixBytes, "record prefix", kRecordPrefixBytes, record);
      const std::uint8_t opcode = record[0];
      const std::uint64_t length = read_u64(std::span<const std::uint8_t>(record).subspan(1));
      if (opcode == static_cast<std::uint8_t>(Opcode::data_end)) {
        const auto content = file.read(offset + kRecordPrefixBytes, length, "Data End record", 64);
        if (content.size() >= 4) {
          const std::uint32_t stored = static_cast<std::uint32_t>(content[0]) | static_cast<std::uint32_t>(content[1]) << 8 |
                                       static_cast<std::uint32_t>(content[2]) << 16 | static_cast<std::uint32_t>(content[3]) << 24;
          if (stored != 0 && stored != crc)
            report.problems.push_back({offset, fmt::format("Data End at offset {}: data section CRC mismatch (stored 0x{:08x}, computed 0x{:08x})",
                                                           offset, stored, crc)});
        }
        break;
      }
      if (opcode == static_cast<std::uint8_t>(Opcode::footer)) break;
      if (opcode == 0 || length > size - offset - kRecordPrefixBytes) {
        report.problems.push_back({offset, fmt::format("{} record at offset {} claims {} bytes but the file has {} after it; the data "
                                                       "section cannot be read past it", opcode_name(opcode), offset, length,
                                                       size - offset - kRecordPrefixBytes)});
        break;
      }
      const std::uint64_t whole = kRecordPrefixBytes + length;
      file.read_into(offset, whole, opcode_name(opcode), limits.max_chunk_bytes + 1024, record);
      crc = crc32(record, crc);
      if (opcode == static_cast<std::uint8_t>(Opcode::chunk)) {
        ++report.chunks;
        ChunkIndex index;
        index.chunk_start_offset = offset;
        index.chunk_length = whole;
        scanned.push_back(index);
        last_chunk_messages.clear();
        last_chunk_loaded = false;
        try {
          const LoadedChunk chunk = reader->read_chunk(index);
          for (const auto& m : chunk.messages) {
            if (reader->channels().count(m.header.channel_id) == 0)
              report.problems.push_back({offset, fmt::format("Chunk at offset {}: message on unknown channel {}", offset, m.header.channel_id)});
            if (m.header.log_time < chunk.header.message_start_time || m.header.log_time > chunk.header.message_end_time)
              report.problems.push_back({offset, fmt::format("Chunk at offset {}: message log time {} outside the chunk's range", offset, m.header.log_time)});
            last_chunk_messages[m.record_offset] = m.header;
          }
          report.messages += chunk.messages.size();
          last_chunk_loaded = true;
        } catch (const McapError& e) {
          report.problems.push_back({offset, e.what()});
        }
      } else if (opcode == static_cast<std::uint8_t>(Opcode::message_index)) {
        try {
          ByteReader r(std::span<const std::uint8_t>(record).subspan(kRecordPrefixBytes), offset + kRecordPrefixBytes, "Message Index");
          const MessageIndex index = parse_message_index(r);
          if (last_chunk_loaded) {
            for (const auto& [time, at] : index.entries) {
              const auto it = last_chunk_messages.find(at);
              if (it == last_chunk_messages.end() || it->second.channel_id != index.channel_id || it->second.log_time != time) {
                report.problems.push_back({offset, fmt::format("Message Index at offset {}: entry (time {}, chunk offset {}) matches no "
                                                               "message of channel {}", offset, time, at, index.channel_id)});
                break;
              }
            }
          }
        } catch (const McapError& e) {
          report.problems.push_back({offset, e.what()});
        }
      }
      offset += whole;
    }
  } catch (const McapError& e) {
    report.problems.push_back({e.offset(), e.what()});
  }

  if (reader->has_summary()) {
    const auto& summary = reader->chunk_indexes();
    if (summary.size() != scanned.size())
      report.problems.push_back({McapError::kNoOffset, fmt::format("summary lists {} chunks, the data section holds {}", summary.size(), scanned.size())});
    for (std::size_t i = 0; i < std::min(summary.size(), scanned.size()); ++i)
      if (summary[i].chunk_start_offset != scanned[i].chunk_start_offset || summary[i].chunk_length != scanned[i].chunk_length)
        report.problems.push_back({scanned[i].chunk_start_offset,
                                   fmt::format("Chunk Index {} points at offset {} (length {}), the chunk is at offset {} (length {})", i,
                                               summary[i].chunk_start_offset, summary[i].chunk_length, scanned[i].chunk_start_offset,
                                               scanned[i].chunk_length)});
    if (reader->statistics().message_count != report.messages && report.problems.empty())
      report.problems.push_back({McapError::kNoOffset, fmt::format("Statistics count {} messages, the chunks hold {}",
                                                                    reader->statistics().message_count, report.messages)});
  }
  return report;
}

}  // namespace fluidcast::mcap
