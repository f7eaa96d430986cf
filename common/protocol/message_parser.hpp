#pragma once
/// Socket-free framing for size-prefixed FlatBuffers: bytes in, verified messages out.
/// Used by the server's sessions, the stream client and the fuzz target alike.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fluidcast/fluidcast_generated.h"

namespace fluidcast {

/// Limits applied to every message before any of its fields is read.
struct ParserLimits {
  /// Largest accepted FlatBuffer (excluding the 4-byte prefix); longer lengths are rejected
  /// before a single byte of the body is buffered.
  std::size_t max_message_bytes = 4096;
  /// FlatBuffers Verifier: maximum nesting of tables and vectors.
  std::uint32_t max_depth = 16;
  /// FlatBuffers Verifier: maximum number of tables in one message.
  std::uint32_t max_tables = 1024;
};

enum class ParseStatus { good, need_more, bad };

/// Result of checking one complete size-prefixed buffer.
struct VerifyResult {
  ParseStatus status = ParseStatus::need_more;
  /// Why the bytes are bad (empty otherwise); safe to show to a user or send to the peer.
  std::string error;
  /// Total bytes of the message including the prefix (valid when good, or when the header
  /// was readable).
  std::size_t message_bytes = 0;
};

/// Checks a buffer that starts with a size prefix: length against the limit, identifier, and
/// the FlatBuffers Verifier. need_more when the buffer is shorter than the prefix says.
[[nodiscard]] VerifyResult verify_message(std::span<const std::uint8_t> bytes,
                                          const ParserLimits& limits);

/// The root Message of a buffer that verify_message() accepted.
[[nodiscard]] const wire::Message* message_root(std::span<const std::uint8_t> verified_bytes);

/// Incremental parser: feed() whatever the socket delivered, then call next() until it says
/// need_more. Once it says bad the stream is unusable (framing is lost) and it stays bad.
/// Memory held is at most one maximal message plus the bytes of one feed().
class MessageParser {
 public:
  explicit MessageParser(ParserLimits limits = {}) : limits_(limits) {}

  /// Appends received bytes.
  void feed(std::span<const std::uint8_t> bytes);

  struct Next {
    ParseStatus status = ParseStatus::need_more;
    /// The verified message, valid until the next feed() or next().
    const wire::Message* message = nullptr;
    /// Its bytes, size prefix included, valid likewise.
    std::span<const std::uint8_t> bytes;
    std::string error;
  };
  /// The next complete message, if the buffered bytes hold one.
  [[nodiscard]] Next next();

  /// Bytes received but not yet returned as messages.
  [[nodiscard]] std::size_t buffered() const { return buffer_.size() - read_; }
  [[nodiscard]] const ParserLimits& limits() const { return limits_; }

 private:
  ParserLimits limits_;
  std::vector<std::uint8_t> buffer_;
  std::size_t read_ = 0;
  std::string failed_;
};

}  // namespace fluidcast
