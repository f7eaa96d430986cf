#include "mcap/records.hpp"

#include <fmt/format.h>

namespace fluidcast::mcap {

namespace {
std::uint8_t op(Opcode o) { return static_cast<std::uint8_t>(o); }
}  // namespace

std::string opcode_name(std::uint8_t opcode) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::header: return "Header";
    case Opcode::footer: return "Footer";
    case Opcode::schema: return "Schema";
    case Opcode::channel: return "Channel";
    case Opcode::message: return "Message";
    case Opcode::chunk: return "Chunk";
    case Opcode::message_index: return "Message Index";
    case Opcode::chunk_index: return "Chunk Index";
    case Opcode::attachment: return "Attachment";
    case Opcode::metadata: return "Metadata";
    case Opcode::data_end: return "Data End";
    case Opcode::attachment_index: return "Attachment Index";
    case Opcode::metadata_index: return "Metadata Index";
    case Opcode::statistics: return "Statistics";
    case Opcode::summary_offset: return "Summary Offset";
  }
  return fmt::format("opcode 0x{:02x}", opcode);
}

void write_record(ByteWriter& w, const Header& r) {
  const auto at = w.begin_record(op(Opcode::header));
  w.string(r.profile);
  w.string(r.library);
  w.end_record(at);
}

void write_record(ByteWriter& w, const Footer& r) {
  const auto at = w.begin_record(op(Opcode::footer));
  w.u64(r.summary_start);
  w.u64(r.summary_offset_start);
  w.u32(r.summary_crc);
  w.end_record(at);
}

void write_record(ByteWriter& w, const Schema& r) {
  const auto at = w.begin_record(op(Opcode::schema));
  w.u16(r.id);
  w.string(r.name);
  w.string(r.encoding);
  w.u32(static_cast<std::uint32_t>(r.data.size()));
  w.raw(r.data);
  w.end_record(at);
}

void write_record(ByteWriter& w, const Channel& r) {
  const auto at = w.begin_record(op(Opcode::channel));
  w.u16(r.id);
  w.u16(r.schema_id);
  w.string(r.topic);
  w.string(r.message_encoding);
  w.string_map(r.metadata);
  w.end_record(at);
}

void write_message_record(ByteWriter& w, const MessageHeader& r, std::span<const std::uint8_t> data) {
  const auto at = w.begin_record(op(Opcode::message));
  w.u16(r.channel_id);
  w.u32(r.sequence);
  w.u64(r.log_time);
  w.u64(r.publish_time);
  w.raw(data);
  w.end_record(at);
}

void write_record(ByteWriter& w, const MessageIndex& r) {
  const auto at = w.begin_record(op(Opcode::message_index));
  w.u16(r.channel_id);
  const auto array = w.begin_length32();
  for (const auto& [time, offset] : r.entries) {
    w.u64(time);
    w.u64(offset);
  }
  w.end_length32(array);
  w.end_record(at);
}

void write_record(ByteWriter& w, const ChunkIndex& r) {
  const auto at = w.begin_record(op(Opcode::chunk_index));
  w.u64(r.message_start_time);
  w.u64(r.message_end_time);
  w.u64(r.chunk_start_offset);
  w.u64(r.chunk_length);
  const auto map = w.begin_length32();
  for (const auto& [channel, offset] : r.message_index_offsets) {
    w.u16(channel);
    w.u64(offset);
  }
  w.end_length32(map);
  w.u64(r.message_index_length);
  w.string(r.compression);
  w.u64(r.compressed_size);
  w.u64(r.uncompressed_size);
  w.end_record(at);
}

void write_record(ByteWriter& w, const Metadata& r) {
  const auto at = w.begin_record(op(Opcode::metadata));
  w.string(r.name);
  w.string_map(r.entries);
  w.end_record(at);
}

void write_record(ByteWriter& w, const MetadataIndex& r) {
  const auto at = w.begin_record(op(Opcode::metadata_index));
  w.u64(r.offset);
  w.u64(r.length);
  w.string(r.name);
  w.end_record(at);
}

void write_record(ByteWriter& w, const Statistics& r) {
  const auto at = w.begin_record(op(Opcode::statistics));
  w.u64(r.message_count);
  w.u16(r.schema_count);
  w.u32(r.channel_count);
  w.u32(r.attachment_count);
  w.u32(r.metadata_count);
  w.u32(r.chunk_count);
  w.u64(r.message_start_time);
  w.u64(r.message_end_time);
  const auto map = w.begin_length32();
  for (const auto& [channel, count] : r.channel_message_counts) {
    w.u16(channel);
    w.u64(count);
  }
  w.end_length32(map);
  w.end_record(at);
}

void write_record(ByteWriter& w, const SummaryOffset& r) {
  const auto at = w.begin_record(op(Opcode::summary_offset));
  w.u8(r.group_opcode);
  w.u64(r.group_start);
  w.u64(r.group_length);
  w.end_record(at);
}

void write_data_end(ByteWriter& w, std::uint32_t data_section_crc) {
  const auto at = w.begin_record(op(Opcode::data_end));
  w.u32(data_section_crc);
  w.end_record(at);
}

std::uint64_t chunk_prefix_bytes(const ChunkHeader& r) {
  return kRecordPrefixBytes + 8 + 8 + 8 + 4 + 4 + r.compression.size() + 8;
}

void write_chunk_prefix(ByteWriter& w, const ChunkHeader& r) {
  w.u8(op(Opcode::chunk));
  w.u64(chunk_prefix_bytes(r) - kRecordPrefixBytes + r.compressed_size);
  w.u64(r.message_start_time);
  w.u64(r.message_end_time);
  w.u64(r.uncompressed_size);
  w.u32(r.uncompressed_crc);
  w.string(r.compression);
  w.u64(r.compressed_size);
}

Header parse_header(ByteReader& r) {
  Header h;
  h.profile = r.string("profile");
  h.library = r.string("library");
  return h;
}

Footer parse_footer(ByteReader& r) {
  Footer f;
  f.summary_start = r.u64("summary_start");
  f.summary_offset_start = r.u64("summary_offset_start");
  f.summary_crc = r.u32("summary_crc");
  return f;
}

Schema parse_schema(ByteReader& r) {
  Schema s;
  s.id = r.u16("id");
  s.name = r.string("name");
  s.encoding = r.string("encoding");
  const auto data = r.take("data", r.u32("data length"));
  s.data.assign(data.begin(), data.end());
  return s;
}

Channel parse_channel(ByteReader& r) {
  Channel c;
  c.id = r.u16("id");
  c.schema_id = r.u16("schema_id");
  c.topic = r.string("topic");
  c.message_encoding = r.string("message_encoding");
  c.metadata = r.string_map("metadata");
  return c;
}

MessageHeader parse_message_header(ByteReader& r) {
  MessageHeader m;
  m.channel_id = r.u16("channel_id");
  m.sequence = r.u32("sequence");
  m.log_time = r.u64("log_time");
  m.publish_time = r.u64("publish_time");
  return m;
}

ChunkHeader parse_chunk_header(ByteReader& r) {
  ChunkHeader c;
  c.message_start_time = r.u64("message_start_time");
  c.message_end_time = r.u64("message_end_time");
  c.uncompressed_size = r.u64("uncompressed_size");
  c.uncompressed_crc = r.u32("uncompressed_crc");
  c.compression = r.string("compression");
  c.compressed_size = r.u64("records length");
  return c;
}

MessageIndex parse_message_index(ByteReader& r) {
  MessageIndex m;
  m.channel_id = r.u16("channel_id");
  ByteReader array = r.sub_reader("records", r.u32("records length"));
  if (array.remaining() % 16 != 0) array.fail("records", "length is not a multiple of 16");
  m.entries.reserve(array.remaining() / 16);
  while (array.remaining() > 0) {
    const std::uint64_t time = array.u64("log_time");
    m.entries.emplace_back(time, array.u64("offset"));
  }
  return m;
}

ChunkIndex parse_chunk_index(ByteReader& r) {
  ChunkIndex c;
  c.message_start_time = r.u64("message_start_time");
  c.message_end_time = r.u64("message_end_time");
  c.chunk_start_offset = r.u64("chunk_start_offset");
  c.chunk_length = r.u64("chunk_length");
  ByteReader map = r.sub_reader("message_index_offsets", r.u32("message_index_offsets length"));
  while (map.remaining() > 0) {
    const std::uint16_t channel = map.u16("message_index_offsets channel");
    c.message_index_offsets[channel] = map.u64("message_index_offsets offset");
  }
  c.message_index_length = r.u64("message_index_length");
  c.compression = r.string("compression");
  c.compressed_size = r.u64("compressed_size");
  c.uncompressed_size = r.u64("uncompressed_size");
  return c;
}

Metadata parse_metadata(ByteReader& r) {
  Metadata m;
  m.name = r.string("name");
  m.entries = r.string_map("metadata");
  return m;
}

MetadataIndex parse_metadata_index(ByteReader& r) {
  MetadataIndex m;
  m.offset = r.u64("offset");
  m.length = r.u64("length");
  m.name = r.string("name");
  return m;
}

Statistics parse_statistics(ByteReader& r) {
  Statistics s;
  s.message_count = r.u64("message_count");
  s.schema_count = r.u16("schema_count");
  s.channel_count = r.u32("channel_count");
  s.attachment_count = r.u32("attachment_count");
  s.metadata_count = r.u32("metadata_count");
  s.chunk_count = r.u32("chunk_count");
  s.message_start_time = r.u64("message_start_time");
  s.message_end_time = r.u64("message_end_time");
  ByteReader map = r.sub_reader("channel_message_counts", r.u32("channel_message_counts length"));
  while (map.remaining() > 0) {
    const std::uint16_t channel = map.u16("channel_message_counts channel");
    s.channel_message_counts[channel] = map.u64("channel_message_counts count");
  }
  return s;
}

SummaryOffset parse_summary_offset(ByteReader& r) {
  SummaryOffset s;
  s.group_opcode = r.u8("group_opcode");
  s.group_start = r.u64("group_start");
  s.group_length = r.u64("group_length");
  return s;
}

}  // namespace fluidcast::mcap
