#include "mcap/mcap_reader.hpp"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>

#include "mcap/compression.hpp"
#include "mcap/mcap_error.hpp"

namespace fluidcast::mcap {

namespace {

struct RecordPrefix {
  std::uint8_t opcode = 0;
  std::uint64_t length = 0;
};

RecordPrefix parse_prefix(std::span<const std::uint8_t> nine) {
  RecordPrefix p;
  p.opcode = nine[0];
  for (std::size_t i = 0; i < 8; ++i) p.length |= static_cast<std::uint64_t>(nine[1 + i]) << (8 * i);
  return p;
}

RecordPrefix read_prefix(const RandomAccessFile& file, std::uint64_t offset) {
  return parse_prefix(file.read(offset, kRecordPrefixBytes, "record prefix", kRecordPrefixBytes));
}

/// Chunk prefix fields beyond the 9-byte record prefix, up to the records (compression string
/// excluded): 8 + 8 + 8 + 4 + 4 + 8.
constexpr std::uint64_t kChunkFixedBytes = 40;
/// Longest compression name accepted.
constexpr std::uint64_t kMaxCompressionName = 64;

}  // namespace

McapReader::McapReader(const std::filesystem::path& path, ReaderLimits limits) : file_(path), limits_(limits) {
  read_header();
  if (!read_summary()) scan_data_section();
  std::sort(chunk_indexes_.begin(), chunk_indexes_.end(),
            [](const ChunkIndex& a, const ChunkIndex& b) { return a.chunk_start_offset < b.chunk_start_offset; });
}

void McapReader::read_header() {
  const std::string name = file_.path().string();
  if (file_.size() < kMagic.size() + kRecordPrefixBytes)
    throw McapError(fmt::format("{}: not an MCAP file: {} bytes is shorter than magic and header", name, file_.size()), 0);
  const auto magic = file_.read(0, kMagic.size(), "magic", kMagic.size());
  if (!std::equal(magic.begin(), magic.end(), kMagic.begin()))
    throw McapError(fmt::format("{}: not an MCAP file: wrong magic at offset 0", name), 0);
  const RecordPrefix prefix = read_prefix(file_, kMagic.size());
  if (prefix.opcode != static_cast<std::uint8_t>(Opcode::header))
    throw McapError(fmt::format("{}: record at offset 8 is {}, expected the Header", name, opcode_name(prefix.opcode)), 8);
  const std::uint64_t content_at = kMagic.size() + kRecordPrefixBytes;
  const auto content = file_.read(content_at, prefix.length, "Header record", limits_.max_record_bytes);
  ByteReader r(content, content_at, "Header");
  header_ = parse_header(r);
  data_start_ = content_at + prefix.length;
}

bool McapReader::read_summary() {
  const std::uint64_t size = file_.size();
  if (size < data_start_ + kFooterRecordBytes + kMagic.size()) {
    warnings_.push_back("file ends before a footer: it was not closed; indexed by scanning");
    return false;
  }
  const auto tail = file_.read(size - kMagic.size(), kMagic.size(), "trailing magic", kMagic.size());
  if (!std::equal(tail.begin(), tail.end(), kMagic.begin())) {
    warnings_.push_back("no trailing magic: the file was not closed (writer killed?); indexed by scanning");
    return false;
  }
  const std::uint64_t footer_at = size - kMagic.size() - kFooterRecordBytes;
  const auto footer_bytes = file_.read(footer_at, kFooterRecordBytes, "Footer record", kFooterRecordBytes);
  const RecordPrefix prefix = parse_prefix(footer_bytes);
  if (prefix.opcode != static_cast<std::uint8_t>(Opcode::footer) || prefix.length != 20) {
    warnings_.push_back(fmt::format("no Footer record at offset {}; indexed by scanning", footer_at));
    return false;
  }
  ByteReader fr(std::span<const std::uint8_t>(footer_bytes).subspan(kRecordPrefixBytes), footer_at + kRecordPrefixBytes, "Footer");
  const Footer footer = parse_footer(fr);
  if (footer.summary_start == 0) {
    warnings_.push_back("the file has no summary section; indexed by scanning");
    return false;
  }
  if (footer.summary_start < data_start_ || footer.summary_start > footer_at) {
    warnings_.push_back(fmt::format("Footer at offset {}: summary_start {} lies outside the file's records; indexed by scanning",
                                    footer_at, footer.summary_start));
    return false;
  }
  try {
    const auto summary = file_.read(footer.summary_start, footer_at - footer.summary_start, "summary section", limits_.max_chunk_bytes);
    if (footer.summary_crc != 0) {
      const std::uint32_t crc = crc32(std::span<const std::uint8_t>(footer_bytes).first(kFooterRecordBytes - 4), crc32(summary));
      if (crc != footer.summary_crc)
        throw McapError(fmt::format("summary CRC mismatch (stored 0x{:08x}, computed 0x{:08x})", footer.summary_crc, crc),
                        footer.summary_start);
    }
    std::map<std::uint16_t, Schema> schemas;
    std::map<std::uint16_t, Channel> channels;
    std::vector<ChunkIndex> chunks;
    std::vector<MetadataIndex> metadata;
    std::optional<Statistics> statistics;
    std::size_t at = 0;
    while (at < summary.size()) {
      const std::uint64_t offset = footer.summary_start + at;
      if (summary.size() - at < kRecordPrefixBytes) throw McapError(fmt::format("truncated record prefix at offset {}", offset), offset);
      const RecordPrefix p = parse_prefix(std::span<const std::uint8_t>(summary).subspan(at, kRecordPrefixBytes));
      if (p.length > summary.size() - at - kRecordPrefixBytes)
        throw McapError(fmt::format("{} record at offset {} claims {} bytes, past the summary's end", opcode_name(p.opcode), offset, p.length), offset);
      ByteReader r(std::span<const std::uint8_t>(summary).subspan(at + kRecordPrefixBytes, static_cast<std::size_t>(p.length)),
                   offset + kRecordPrefixBytes, "summary");
      switch (static_cast<Opcode>(p.opcode)) {
        case Opcode::schema: { Schema s = parse_schema(r); schemas[s.id] = std::move(s); break; }
        case Opcode::channel: { Channel c = parse_channel(r); channels[c.id] = std::move(c); break; }
        case Opcode::chunk_index: chunks.push_back(parse_chunk_index(r)); break;
        case Opcode::metadata_index: metadata.push_back(parse_metadata_index(r)); break;
        case Opcode::statistics: statistics = parse_statistics(r); break;
        default: break;  // summary offsets, attachment indexes, unknown records: not needed
      }
      at += static_cast<std::size_t>(kRecordPrefixBytes + p.length);
    }
    schemas_ = std::move(schemas);
    channels_ = std::move(channels);
    chunk_indexes_ = std::move(chunks);
    metadata_indexes_ = std::move(metadata);
    if (statistics) {
      statistics_ = *statistics;
    } else {
      statistics_.chunk_count = static_cast<std::uint32_t>(chunk_indexes_.size());
    }
  } catch (const McapError& e) {
    warnings_.push_back(fmt::format("summary unusable ({}); indexed by scanning", e.what()));
    return false;
  }
  has_summary_ = true;
  return true;
}

void McapReader::note_schema_or_channel(std::uint8_t opcode, ByteReader& content) {
  if (opcode == static_cast<std::uint8_t>(Opcode::schema)) {
    Schema s = parse_schema(content);
    schemas_[s.id] = std::move(s);
  } else {
    Channel c = parse_channel(content);
    channels_[c.id] = std::move(c);
  }
}

void McapReader::scan_data_section() {
  const std::uint64_t size = file_.size();
  std::uint64_t offset = data_start_;
  bool chunk_open = false;  // the last record was a chunk or one of its message indexes
  statistics_ = Statistics{};
  while (offset < size) {
    if (size - offset < kRecordPrefixBytes) {
      warnings_.push_back(fmt::format("{} stray bytes at offset {} (a record cut short); scanning stops", size - offset, offset));
      break;
    }
    const RecordPrefix p = read_prefix(file_, offset);
    const std::string name = opcode_name(p.opcode);
    if (p.opcode == 0) {
      warnings_.push_back(fmt::format("invalid opcode 0x00 at offset {}; scanning stops", offset));
      break;
    }
    if (p.length > size - offset - kRecordPrefixBytes) {
      warnings_.push_back(fmt::format("{} record at offset {} claims {} bytes but only {} remain (cut short, e.g. the writer "
                                      "was killed); scanning stops there",
                                      name, offset, p.length, size - offset - kRecordPrefixBytes));
      break;
    }
    const std::uint64_t content_at = offset + kRecordPrefixBytes;
    bool stop = false;
    try {
      switch (static_cast<Opcode>(p.opcode)) {
        case Opcode::chunk: {
          const std::uint64_t head = std::min(p.length, kChunkFixedBytes + kMaxCompressionName);
          const auto bytes = file_.read(content_at, head, "Chunk record", head);
          ByteReader r(bytes, content_at, "Chunk");
          const ChunkHeader h = parse_chunk_header(r);
          const std::uint64_t fixed = kChunkFixedBytes + h.compression.size();
          if (h.compressed_size != p.length - fixed)
            throw McapError(fmt::format("Chunk at offset {}: records length {} does not match the record length {}", offset,
                                        h.compressed_size, p.length),
                            offset);
          ChunkIndex index;
          index.message_start_time = h.message_start_time;
          index.message_end_time = h.message_end_time;
          index.chunk_start_offset = offset;
          index.chunk_length = kRecordPrefixBytes + p.length;
          index.compression = h.compression;
          index.compressed_size = h.compressed_size;
          index.uncompressed_size = h.uncompressed_size;
          chunk_indexes_.push_back(std::move(index));
          chunk_open = true;
          break;
        }
        case Opcode::message_index: {
          const auto bytes = file_.read(content_at, p.length, "Message Index record", limits_.max_record_bytes);
          ByteReader r(bytes, content_at, "Message Index");
          const MessageIndex m = parse_message_index(r);
          if (chunk_open) {
            ChunkIndex& chunk = chunk_indexes_.back();
            chunk.message_index_offsets[m.channel_id] = offset;
            chunk.message_index_length += kRecordPrefixBytes + p.length;
          }
          statistics_.message_count += m.entries.size();
          statistics_.channel_message_counts[m.channel_id] += m.entries.size();
          break;
        }
        case Opcode::schema:
        case Opcode::channel: {
          const auto bytes = file_.read(content_at, p.length, "record", limits_.max_record_bytes);
          ByteReader r(bytes, content_at, p.opcode == static_cast<std::uint8_t>(Opcode::schema) ? "Schema" : "Channel");
          note_schema_or_channel(p.opcode, r);
          chunk_open = false;
          break;
        }
        case Opcode::metadata: {
          const auto bytes = file_.read(content_at, p.length, "Metadata record", limits_.max_record_bytes);
          ByteReader r(bytes, content_at, "Metadata");
          metadata_indexes_.push_back(MetadataIndex{offset, kRecordPrefixBytes + p.length, parse_metadata(r).name});
          chunk_open = false;
          break;
        }
        case Opcode::message:
          warnings_.push_back(fmt::format("Message record outside a chunk at offset {} ignored", offset));
          chunk_open = false;
          break;
        case Opcode::data_end:
        case Opcode::footer:
          stop = true;
          break;
        default:
          chunk_open = false;  // unknown or unneeded records are skipped, as the specification says
          break;
      }
    } catch (const McapError& e) {
      warnings_.push_back(fmt::format("{} (record at offset {}); scanning stops", e.what(), offset));
      break;
    }
    if (stop) break;
    offset = content_at + p.length;
  }
  statistics_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<std::uint32_t>(channels_.size());
  statistics_.chunk_count = static_cast<std::uint32_t>(chunk_indexes_.size());
  statistics_.metadata_count = static_cast<std::uint32_t>(metadata_indexes_.size());
  if (!chunk_indexes_.empty()) {
    statistics_.message_start_time = chunk_indexes_.front().message_start_time;
    statistics_.message_end_time = chunk_indexes_.front().message_end_time;
    for (const auto& c : chunk_indexes_) {
      statistics_.message_start_time = std::min(statistics_.message_start_time, c.message_start_time);
      statistics_.message_end_time = std::max(statistics_.message_end_time, c.message_end_time);
    }
  }
}

std::optional<Channel> McapReader::channel_by_topic(std::string_view topic) const {
  for (const auto& [id, channel] : channels_)
    if (channel.topic == topic) return channel;
  return std::nullopt;
}

Metadata McapReader::read_metadata(const MetadataIndex& index) const {
  const RecordPrefix p = read_prefix(file_, index.offset);
  if (p.opcode != static_cast<std::uint8_t>(Opcode::metadata))
    throw McapError(fmt::format("{}: Metadata Index points at offset {} which holds {}", path().string(), index.offset,
                                opcode_name(p.opcode)),
                    index.offset);
  const auto bytes = file_.read(index.offset + kRecordPrefixBytes, p.length, "Metadata record", limits_.max_record_bytes);
  ByteReader r(bytes, index.offset + kRecordPrefixBytes, "Metadata");
  return parse_metadata(r);
}

LoadedChunk McapReader::read_chunk(const ChunkIndex& index) const {
  const std::uint64_t at = index.chunk_start_offset;
  const std::string where = fmt::format("{}: Chunk at offset {}", path().string(), at);
  const RecordPrefix p = read_prefix(file_, at);
  if (p.opcode != static_cast<std::uint8_t>(Opcode::chunk))
    throw McapError(fmt::format("{}: expected a Chunk record, found {}", where, opcode_name(p.opcode)), at);
  if (index.chunk_length != 0 && kRecordPrefixBytes + p.length != index.chunk_length)
    throw McapError(fmt::format("{}: record length {} disagrees with the chunk index ({})", where, kRecordPrefixBytes + p.length,
                                index.chunk_length),
                    at);
  LoadedChunk chunk;
  chunk.file_offset = at;
  std::vector<std::uint8_t> raw;
  file_.read_into(at + kRecordPrefixBytes, p.length, "Chunk record", limits_.max_chunk_bytes + kChunkFixedBytes + kMaxCompressionName, raw);
  ByteReader r(raw, at + kRecordPrefixBytes, "Chunk");
  chunk.header = parse_chunk_header(r);
  if (chunk.header.compressed_size != r.remaining())
    throw McapError(fmt::format("{}: records length {} disagrees with the record length ({} bytes left)", where,
                                chunk.header.compressed_size, r.remaining()),
                    at);
  if (chunk.header.uncompressed_size > limits_.max_chunk_bytes)
    throw McapError(fmt::format("{}: declares {} uncompressed bytes, over the limit of {} (refusing a possible decompression bomb)",
                                where, chunk.header.uncompressed_size, limits_.max_chunk_bytes),
                    at);
  try {
    chunk.records = decompress(chunk.header.compression, r.rest(), chunk.header.uncompressed_size);
  } catch (const McapError& e) {
    throw McapError(fmt::format("{}: {}", where, e.what()), at);
  }
  if (chunk.header.uncompressed_crc != 0) {
    const std::uint32_t crc = crc32(chunk.records);
    if (crc != chunk.header.uncompressed_crc)
      throw McapError(fmt::format("{}: CRC mismatch (stored 0x{:08x}, computed 0x{:08x}): the chunk is damaged", where,
                                  chunk.header.uncompressed_crc, crc),
                      at);
  }
  std::size_t pos = 0;
  const std::span<const std::uint8_t> records(chunk.records);
  while (pos < records.size()) {
    if (records.size() - pos < kRecordPrefixBytes)
      throw McapError(fmt::format("{}: truncated record prefix at chunk offset {}", where, pos), at);
    const RecordPrefix rp = parse_prefix(records.subspan(pos, kRecordPrefixBytes));
    if (rp.length > records.size() - pos - kRecordPrefixBytes)
      throw McapError(fmt::format("{}: {} record at chunk offset {} claims {} bytes, past the chunk's end", where,
                                  opcode_name(rp.opcode), pos, rp.length),
                      at);
    if (rp.opcode == static_cast<std::uint8_t>(Opcode::message)) {
      ByteReader mr(records.subspan(pos + kRecordPrefixBytes, static_cast<std::size_t>(rp.length)), at, "Message (in chunk)");
      ChunkMessage m;
      m.header = parse_message_header(mr);
      m.record_offset = pos;
      m.data = mr.rest();
      chunk.messages.push_back(m);
    }
    pos += static_cast<std::size_t>(kRecordPrefixBytes + rp.length);
  }
  return chunk;
}

std::vector<MessageIndex> McapReader::read_message_indexes(const ChunkIndex& index) const {
  std::vector<MessageIndex> out;
  for (const auto& [channel, offset] : index.message_index_offsets) {
    const RecordPrefix p = read_prefix(file_, offset);
    if (p.opcode != static_cast<std::uint8_t>(Opcode::message_index))
      throw McapError(fmt::format("{}: message index of channel {} for the chunk at offset {} points at offset {} which holds {}",
                                  path().string(), channel, index.chunk_start_offset, offset, opcode_name(p.opcode)),
                      offset);
    const auto bytes = file_.read(offset + kRecordPrefixBytes, p.length, "Message Index record", limits_.max_record_bytes);
    ByteReader r(bytes, offset + kRecordPrefixBytes, "Message Index");
    out.push_back(parse_message_index(r));
  }
  return out;
}

}  // namespace fluidcast::mcap
