#include "mcap/mcap_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "mcap/mcap_error.hpp"

namespace fluidcast::mcap {

McapWriter::McapWriter(const std::filesystem::path& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapError(fmt::format("{}: cannot create: {}", path.string(), std::strerror(errno)));
  std::vector<std::uint8_t> bytes(kMagic.begin(), kMagic.end());
  ByteWriter w(bytes);
  write_record(w, Header{options_.profile, options_.library});
  write_out(bytes);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const McapError&) {
    // A destructor must not throw; close() explicitly to see the error.
  }
  if (fd_ >= 0) ::close(fd_);
}

void McapWriter::write_out(std::span<const std::uint8_t> bytes) {
  data_crc_ = crc32(bytes, data_crc_);
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw McapError(fmt::format("{}: write failed at offset {}: {}", path_.string(), stats_.file_bytes, std::strerror(errno)),
                      stats_.file_bytes);
    }
    bytes = bytes.subspan(static_cast<std::size_t>(n));
    stats_.file_bytes += static_cast<std::uint64_t>(n);
  }
}

std::uint16_t McapWriter::add_schema(std::string name, std::string encoding, std::span<const std::uint8_t> data) {
  Schema s;
  s.id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  s.name = std::move(name);
  s.encoding = std::move(encoding);
  s.data.assign(data.begin(), data.end());
  std::vector<std::uint8_t> bytes;
  ByteWriter w(bytes);
  write_record(w, s);
  write_out(bytes);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string topic, std::string message_encoding,
                                      std::map<std::string, std::string> metadata) {
  Channel c;
  c.id = static_cast<std::uint16_t>(channels_.size());
  c.schema_id = schema_id;
  c.topic = std::move(topic);
  c.message_encoding = std::move(message_encoding);
  c.metadata = std::move(metadata);
  std::vector<std::uint8_t> bytes;
  ByteWriter w(bytes);
  write_record(w, c);
  write_out(bytes);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::add_metadata(const Metadata& metadata) {
  std::vector<std::uint8_t> bytes;
  ByteWriter w(bytes);
  write_record(w, metadata);
  metadata_indexes_.push_back(MetadataIndex{stats_.file_bytes, bytes.size(), metadata.name});
  write_out(bytes);
  ++statistics_.metadata_count;
}

void McapWriter::write_message(const MessageHeader& header, std::span<const std::uint8_t> data) {
  if (closed_) throw McapError(fmt::format("{}: write_message after close", path_.string()));
  if (header.channel_id >= channels_.size())
    throw McapError(fmt::format("{}: message on unknown channel {}", path_.string(), header.channel_id));
  if (chunk_message_indexes_.empty() && chunk_records_.empty()) {
    chunk_start_time_ = header.log_time;
    chunk_end_time_ = header.log_time;
  }
  chunk_start_time_ = std::min(chunk_start_time_, header.log_time);
  chunk_end_time_ = std::max(chunk_end_time_, header.log_time);
  auto& index = chunk_message_indexes_[header.channel_id];
  index.channel_id = header.channel_id;
  index.entries.emplace_back(header.log_time, chunk_records_.size());
  ByteWriter w(chunk_records_);
  write_message_record(w, header, data);

  if (!any_message_) {
    statistics_.message_start_time = header.log_time;
    statistics_.message_end_time = header.log_time;
    any_message_ = true;
  }
  statistics_.message_start_time = std::min(statistics_.message_start_time, header.log_time);
  statistics_.message_end_time = std::max(statistics_.message_end_time, header.log_time);
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[header.channel_id];
  ++stats_.messages;
  if (chunk_records_.size() >= options_.chunk_target_bytes) finish_chunk();
}

void McapWriter::flush() {
  if (!closed_) finish_chunk();
}

void McapWriter::finish_chunk() {
  if (chunk_records_.empty()) return;
  ChunkHeader header;
  header.message_start_time = chunk_start_time_;
  header.message_end_time = chunk_end_time_;
  header.uncompressed_size = chunk_records_.size();
  header.uncompressed_crc = crc32(chunk_records_);
  header.compression = std::string(compression_name(options_.compression));
  std::vector<std::uint8_t> payload;
  if (options_.compression != Compression::none) payload = compress(options_.compression, chunk_records_, options_.compression_level);
  const std::span<const std::uint8_t> body = options_.compression == Compression::none
                                                 ? std::span<const std::uint8_t>(chunk_records_)
                                                 : std::span<const std::uint8_t>(payload);
  header.compressed_size = body.size();

  ChunkIndex index;
  index.message_start_time = header.message_start_time;
  index.message_end_time = header.message_end_time;
  index.chunk_start_offset = stats_.file_bytes;
  index.chunk_length = chunk_prefix_bytes(header) + body.size();
  index.compression = header.compression;
  index.compressed_size = body.size();
  index.uncompressed_size = header.uncompressed_size;

  // Chunk and message indexes leave in one write(), so a killed writer loses the whole chunk or
  // none of it (a torn write still leaves every earlier chunk intact).
  std::vector<std::uint8_t> out;
  out.reserve(chunk_prefix_bytes(header) + body.size() + 64 * chunk_message_indexes_.size());
  ByteWriter w(out);
  write_chunk_prefix(w, header);
  w.raw(body);
  const std::uint64_t indexes_start = index.chunk_start_offset + out.size();
  for (const auto& [channel, message_index] : chunk_message_indexes_) {
    index.message_index_offsets[channel] = index.chunk_start_offset + out.size();
    write_record(w, message_index);
  }
  index.message_index_length = index.chunk_start_offset + out.size() - indexes_start;
  write_out(out);
  if (options_.sync_each_chunk && ::fdatasync(fd_) != 0)
    throw McapError(fmt::format("{}: fdatasync failed: {}", path_.string(), std::strerror(errno)));

  stats_.uncompressed_chunk_bytes += header.uncompressed_size;
  stats_.compressed_chunk_bytes += body.size();
  ++stats_.chunks;
  chunk_indexes_.push_back(std::move(index));
  chunk_records_.clear();
  chunk_message_indexes_.clear();
}

void McapWriter::close() {
  if (closed_) return;
  finish_chunk();
  closed_ = true;
  write_summary();
  if (::fsync(fd_) != 0) throw McapError(fmt::format("{}: fsync failed: {}", path_.string(), std::strerror(errno)));
}

void McapWriter::write_summary() {
  std::vector<std::uint8_t> data_end;
  ByteWriter dw(data_end);
  write_data_end(dw, data_crc_);  // CRC of every byte before this record, magic included
  write_out(data_end);

  const std::uint64_t summary_start = stats_.file_bytes;
  std::vector<std::uint8_t> summary;
  ByteWriter w(summary);
  std::vector<SummaryOffset> offsets;
  auto group = [&](Opcode opcode, auto&& write_group) {
    const std::size_t begin = summary.size();
    write_group();
    if (summary.size() > begin)
      offsets.push_back(SummaryOffset{static_cast<std::uint8_t>(opcode), summary_start + begin, summary.size() - begin});
  };
  group(Opcode::schema, [&] { for (const auto& s : schemas_) write_record(w, s); });
  group(Opcode::channel, [&] { for (const auto& c : channels_) write_record(w, c); });
  statistics_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<std::uint32_t>(channels_.size());
  statistics_.chunk_count = static_cast<std::uint32_t>(chunk_indexes_.size());
  group(Opcode::statistics, [&] { write_record(w, statistics_); });
  group(Opcode::metadata_index, [&] { for (const auto& m : metadata_indexes_) write_record(w, m); });
  group(Opcode::chunk_index, [&] { for (const auto& c : chunk_indexes_) write_record(w, c); });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& o : offsets) write_record(w, o);

  Footer footer{summary_start, summary_offset_start, 0};
  std::vector<std::uint8_t> footer_bytes;
  ByteWriter fw(footer_bytes);
  write_record(fw, footer);
  // The summary CRC covers the summary, the summary offsets and the footer up to its crc field.
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(footer_bytes).first(footer_bytes.size() - 4), crc32(summary));
  for (int i = 0; i < 4; ++i) footer_bytes[footer_bytes.size() - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  summary.insert(summary.end(), footer_bytes.begin(), footer_bytes.end());
  summary.insert(summary.end(), kMagic.begin(), kMagic.end());
  write_out(summary);
}

}  // namespace fluidcast::mcap
