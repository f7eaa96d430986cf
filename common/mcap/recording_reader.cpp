#include "mcap/recording_reader.hpp"

#include <algorithm>
#include <memory>

#include <fmt/format.h>

#include "mcap/mcap_error.hpp"
#include "mcap/recording_layout.hpp"
#include "protocol/message_parser.hpp"

namespace fluidcast::mcap {

namespace {

/// Rebuilds the size-prefixed message from a message's data and verifies it.
SharedBuffer verified_message(std::span<const std::uint8_t> data, wire::Payload expected, const std::string& where) {
  if (data.size() > kMaxServerMessageBytes)
    throw McapError(fmt::format("{}: message of {} bytes is over the limit of {}", where, data.size(), kMaxServerMessageBytes));
  std::vector<std::uint8_t> bytes(kSizePrefixBytes + data.size());
  const auto size = static_cast<std::uint32_t>(data.size());
  for (std::size_t i = 0; i < 4; ++i) bytes[i] = static_cast<std::uint8_t>(size >> (8 * i));
  std::copy(data.begin(), data.end(), bytes.begin() + kSizePrefixBytes);
  const VerifyResult v = verify_message(bytes, ParserLimits{kMaxServerMessageBytes, 16, 1024});
  if (v.status != ParseStatus::good)
    throw McapError(fmt::format("{}: not a valid fluidcast message: {}", where, v.error.empty() ? "incomplete" : v.error));
  const wire::Message* m = message_root(bytes);
  if (m->payload_type() != expected)
    throw McapError(fmt::format("{}: holds a {} message, expected {}", where, payload_name(m->payload_type()), payload_name(expected)));
  return std::make_shared<const Buffer>(std::move(bytes));
}

}  // namespace

RecordingReader::RecordingReader(const std::filesystem::path& path, ReaderLimits limits)
    : reader_(path, limits), warnings_(reader_.warnings()) {
  const auto frames = reader_.channel_by_topic(kFramesTopic);
  const auto scene = reader_.channel_by_topic(kSceneTopic);
  if (!frames || !scene)
    throw McapError(fmt::format("{}: not a fluidcast recording: no {} and {} channels", path.string(), kFramesTopic, kSceneTopic));
  frames_channel_ = frames->id;
  scene_channel_ = scene->id;

  const auto& chunks = reader_.chunk_indexes();
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    bool indexed = false;
    if (reader_.has_summary()) {
      if (chunks[c].message_index_offsets.count(frames_channel_) == 0) continue;
      try {
        std::vector<FrameEntry> entries;
        for (const auto& index : reader_.read_message_indexes(chunks[c])) {
          if (index.channel_id != frames_channel_) continue;
          for (const auto& [time, offset] : index.entries) entries.push_back(FrameEntry{time, c, offset});
        }
        frames_.insert(frames_.end(), entries.begin(), entries.end());
        indexed = true;
      } catch (const McapError& e) {
        warnings_.push_back(fmt::format("damaged message index, reading the chunk instead: {}", e.what()));
      }
    }
    if (!indexed) {
      // No summary (or a damaged index): trust only what a complete, CRC-checked chunk holds.
      try {
        const LoadedChunk& chunk = load_chunk(c);
        for (const auto& m : chunk.messages)
          if (m.header.channel_id == frames_channel_) frames_.push_back(FrameEntry{m.header.log_time, c, m.record_offset});
      } catch (const McapError& e) {
        warnings_.push_back(fmt::format("skipped a damaged chunk: {}", e.what()));
      }
    }
  }
  std::stable_sort(frames_.begin(), frames_.end(), [](const FrameEntry& a, const FrameEntry& b) { return a.log_time < b.log_time; });
  read_scene();
}

void RecordingReader::read_scene() {
  const auto& chunks = reader_.chunk_indexes();
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    if (reader_.has_summary() && chunks[c].message_index_offsets.count(scene_channel_) == 0) continue;
    const LoadedChunk* chunk = nullptr;
    try {
      chunk = &load_chunk(c);
    } catch (const McapError& e) {
      if (reader_.has_summary()) throw;
      continue;
    }
    for (const auto& m : chunk->messages) {
      if (m.header.channel_id != scene_channel_) continue;
      const auto message = verified_message(m.data, wire::Payload::SceneInfo,
                                            fmt::format("{}: scene message in the chunk at offset {}", reader_.path().string(), chunk->file_offset));
      scene_ = to_scene_info_data(*message_root(message->bytes())->payload_as_SceneInfo());
      return;
    }
  }
  throw McapError(fmt::format("{}: the recording holds no {} message", reader_.path().string(), kSceneTopic));
}

const LoadedChunk& RecordingReader::load_chunk(std::size_t chunk) {
  if (cached_chunk_ != chunk) {
    cached_chunk_.reset();
    cache_ = reader_.read_chunk(reader_.chunk_indexes().at(chunk));
    cached_chunk_ = chunk;
  }
  return cache_;
}

double RecordingReader::start_time() const { return frames_.empty() ? 0.0 : ns_to_sim_time(frames_.front().log_time); }
double RecordingReader::end_time() const { return frames_.empty() ? 0.0 : ns_to_sim_time(frames_.back().log_time); }
double RecordingReader::frame_time(std::size_t index) const { return ns_to_sim_time(frames_.at(index).log_time); }

RecordedFrame RecordingReader::read_frame(std::size_t index) {
  if (index >= frames_.size())
    throw McapError(fmt::format("{}: frame {} requested, the recording has {}", reader_.path().string(), index, frames_.size()));
  const FrameEntry& entry = frames_[index];
  const LoadedChunk& chunk = load_chunk(entry.chunk);
  const std::string where = fmt::format("{}: frame {} in the chunk at offset {}", reader_.path().string(), index, chunk.file_offset);
  const auto it = std::lower_bound(chunk.messages.begin(), chunk.messages.end(), entry.record_offset,
                                   [](const ChunkMessage& m, std::uint64_t offset) { return m.record_offset < offset; });
  if (it == chunk.messages.end() || it->record_offset != entry.record_offset || it->header.channel_id != frames_channel_)
    throw McapError(fmt::format("{}: the message index points at chunk offset {} where no frame starts", where, entry.record_offset),
                    chunk.file_offset);
  RecordedFrame frame;
  frame.message = verified_message(it->data, wire::Payload::Frame, where);
  frame.sim_time = ns_to_sim_time(it->header.log_time);
  frame.wall_ns = static_cast<std::int64_t>(it->header.publish_time);
  frame.index = index;
  return frame;
}

std::size_t RecordingReader::seek(double sim_time) const {
  if (frames_.empty()) return 0;
  const std::uint64_t t = sim_time_to_ns(sim_time);
  const auto it = std::lower_bound(frames_.begin(), frames_.end(), t, [](const FrameEntry& e, std::uint64_t v) { return e.log_time < v; });
  if (it == frames_.begin()) return 0;
  if (it == frames_.end()) return frames_.size() - 1;
  const auto before = std::prev(it);
  const std::uint64_t d_after = it->log_time - t, d_before = t - before->log_time;
  return static_cast<std::size_t>((d_before <= d_after ? before : it) - frames_.begin());
}

std::optional<RecordedFrame> ReplayCursor::next() {
  if (at_end()) return std::nullopt;
  return reader_.read_frame(position_++);
}

}  // namespace fluidcast::mcap
