#pragma once
/// Read-only positional access to a file whose every requested range is checked against its
/// size first, so a lying length or offset becomes a clear error, never a huge allocation.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fluidcast::mcap {

/// An open file read with pread(); move-only, closes on destruction.
class RandomAccessFile {
 public:
  /// Opens `path`; throws McapError naming it when it cannot.
  explicit RandomAccessFile(const std::filesystem::path& path);
  ~RandomAccessFile();
  RandomAccessFile(RandomAccessFile&& other) noexcept;
  RandomAccessFile& operator=(RandomAccessFile&& other) noexcept;
  RandomAccessFile(const RandomAccessFile&) = delete;
  RandomAccessFile& operator=(const RandomAccessFile&) = delete;

  [[nodiscard]] std::uint64_t size() const { return size_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

  /// Reads [offset, offset + n). `what` names the record for the error when the range runs
  /// past the end of the file or n is over `max_bytes`.
  [[nodiscard]] std::vector<std::uint8_t> read(std::uint64_t offset, std::uint64_t n, std::string_view what,
                                               std::uint64_t max_bytes) const;
  /// Reads into `out` (resized to n) to reuse storage.
  void read_into(std::uint64_t offset, std::uint64_t n, std::string_view what, std::uint64_t max_bytes,
                 std::vector<std::uint8_t>& out) const;

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

}  // namespace fluidcast::mcap
