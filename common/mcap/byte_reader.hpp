#pragma once
/// Bounds-checked little-endian reading of MCAP primitives from untrusted bytes. Every read is
/// checked against the end of the record; a short or lying field throws McapError naming the
/// record, the field and the file offset.

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "mcap/mcap_error.hpp"

namespace fluidcast::mcap {

/// Reads the content of one record. `file_offset` is where the content starts in the file, so
/// errors can name the absolute offset; `record` names the record kind ("Chunk", "Schema").
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::uint64_t file_offset, std::string_view record)
      : bytes_(bytes), file_offset_(file_offset), record_(record) {}

  std::uint8_t u8(std::string_view field) { return static_cast<std::uint8_t>(little_endian(field, 1)); }
  std::uint16_t u16(std::string_view field) { return static_cast<std::uint16_t>(little_endian(field, 2)); }
  std::uint32_t u32(std::string_view field) { return static_cast<std::uint32_t>(little_endian(field, 4)); }
  std::uint64_t u64(std::string_view field) { return little_endian(field, 8); }

  /// A uint32-length-prefixed string.
  std::string string(std::string_view field) {
    const auto bytes = take(field, u32(field));
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
  /// `n` raw bytes.
  std::span<const std::uint8_t> take(std::string_view field, std::uint64_t n) {
    if (n > remaining()) fail(field, fmt::format("needs {} bytes but the record has {} left", n, remaining()));
    const auto out = bytes_.subspan(position_, static_cast<std::size_t>(n));
    position_ += static_cast<std::size_t>(n);
    return out;
  }
  /// A uint32 byte-length-prefixed Map<string, string>.
  std::map<std::string, std::string> string_map(std::string_view field) {
    ByteReader inner = sub_reader(field, u32(field));
    std::map<std::string, std::string> out;
    while (inner.remaining() > 0) {
      std::string key = inner.string(field);
      out[std::move(key)] = inner.string(field);
    }
    return out;
  }
  /// A reader over the next `n` bytes (a length-prefixed array or map), advancing past them.
  ByteReader sub_reader(std::string_view field, std::uint64_t n) {
    const std::uint64_t at = file_offset_ + position_;
    return ByteReader(take(field, n), at, record_);
  }
  /// Everything not read yet.
  std::span<const std::uint8_t> rest() { return take("data", remaining()); }

  [[nodiscard]] std::size_t remaining() const { return bytes_.size() - position_; }
  [[nodiscard]] std::uint64_t file_offset() const { return file_offset_ + position_; }

  [[noreturn]] void fail(std::string_view field, std::string_view why) const {
    throw McapError(fmt::format("{} record, field {} at offset {}: {}", record_, field,
                                file_offset_ + position_, why),
                    file_offset_ + position_);
  }

 private:
  std::uint64_t little_endian(std::string_view field, std::size_t n) {
    const auto b = take(field, n);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[i]) << (8 * i);
    return v;
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t position_ = 0;
  std::uint64_t file_offset_;
  std::string_view record_;
};

}  // namespace fluidcast::mcap
