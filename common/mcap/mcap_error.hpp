#pragma once
/// The one error type of the MCAP layer: what went wrong, and where in the file.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace fluidcast::mcap {

/// Thrown for malformed, damaged or unreadable recordings and for I/O failures. The message
/// names the file offset and the record it concerns, so a user can find the damage.
class McapError : public std::runtime_error {
 public:
  /// `offset` is the file offset the problem was found at (kNoOffset when none applies).
  McapError(const std::string& what, std::uint64_t offset = kNoOffset)
      : std::runtime_error(what), offset_(offset) {}

  /// Offset of the damaged record, or kNoOffset.
  [[nodiscard]] std::uint64_t offset() const { return offset_; }

  static constexpr std::uint64_t kNoOffset = ~std::uint64_t{0};

 private:
  std::uint64_t offset_;
};

}  // namespace fluidcast::mcap
