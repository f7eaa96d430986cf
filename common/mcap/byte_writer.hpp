#pragma once
/// Little-endian serialisation of MCAP primitives (integers, strings, byte arrays, maps) into a
/// growing byte vector.

#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fluidcast::mcap {

/// Appends MCAP primitives to a byte vector it borrows.
class ByteWriter {
 public:
  /// Writes into `out`, appending after what it already holds.
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { little_endian(v, 2); }
  void u32(std::uint32_t v) { little_endian(v, 4); }
  void u64(std::uint64_t v) { little_endian(v, 8); }
  /// uint32 length prefix + UTF-8 bytes.
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
  }
  /// Bytes without a length prefix.
  void raw(std::span<const std::uint8_t> bytes) { out_.insert(out_.end(), bytes.begin(), bytes.end()); }
  /// Map<string, string> with its uint32 byte-length prefix.
  void string_map(const std::map<std::string, std::string>& map) {
    const std::size_t at = begin_length32();
    for (const auto& [key, value] : map) {
      string(key);
      string(value);
    }
    end_length32(at);
  }
  /// Reserves a uint32 length prefix; end_length32() fills it with the bytes written since.
  [[nodiscard]] std::size_t begin_length32() {
    const std::size_t at = out_.size();
    u32(0);
    return at;
  }
  void end_length32(std::size_t at) { patch(at, out_.size() - at - 4, 4); }
  /// Starts a record: opcode and a uint64 length placeholder; end_record() fills the length.
  [[nodiscard]] std::size_t begin_record(std::uint8_t opcode) {
    u8(opcode);
    const std::size_t at = out_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) { patch(at, out_.size() - at - 8, 8); }

  [[nodiscard]] std::size_t size() const { return out_.size(); }

 private:
  void little_endian(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void patch(std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::vector<std::uint8_t>& out_;
};

}  // namespace fluidcast::mcap
