#include "protocol/message_parser.hpp"

#include <cstring>

#include <fmt/format.h>

#include "protocol/protocol.hpp"

namespace fluidcast {

namespace {

std::uint32_t read_le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

VerifyResult verify_message(std::span<const std::uint8_t> bytes, const ParserLimits& limits) {
  VerifyResult result;
  if (bytes.size() < kSizePrefixBytes) return result;  // need_more
  const std::size_t length = read_le32(bytes.data());
  result.message_bytes = kSizePrefixBytes + length;
  if (length > limits.max_message_bytes) {
    result.status = ParseStatus::bad;
    result.error = fmt::format("message length {} exceeds the limit of {} bytes", length,
                               limits.max_message_bytes);
    return result;
  }
  // A FlatBuffer holds at least its root offset and its 4-byte identifier.
  if (length < 8) {
    result.status = ParseStatus::bad;
    result.error = fmt::format("message length {} is too short for a FlatBuffer", length);
    return result;
  }
  if (bytes.size() < result.message_bytes) return result;  // need_more

  const std::uint8_t* body = bytes.data() + kSizePrefixBytes;
  if (!flatbuffers::BufferHasIdentifier(body, kFileIdentifier)) {
    result.status = ParseStatus::bad;
    std::string got;
    for (int i = 4; i < 8; ++i) {
      const auto c = static_cast<char>(body[i]);
      got += (c >= 0x20 && c < 0x7f) ? std::string(1, c) : fmt::format("\\x{:02x}", body[i]);
    }
    result.error = fmt::format("wrong file identifier '{}' (expected '{}')", got, kFileIdentifier);
    return result;
  }
  flatbuffers::Verifier::Options options;
  options.max_depth = limits.max_depth;
  options.max_tables = limits.max_tables;
  // Verify with the prefix included: the builder aligns the buffer from the prefix on, so
  // alignment checks are only meaningful relative to the prefix's first byte.
  flatbuffers::Verifier verifier(bytes.data(), result.message_bytes, options);
  if (!wire::VerifySizePrefixedMessageBuffer(verifier)) {
    result.status = ParseStatus::bad;
    result.error = "message does not verify as a fluidcast FlatBuffer";
    return result;
  }
  if (wire::GetMessage(body)->payload_type() == wire::Payload::NONE) {
    result.status = ParseStatus::bad;
    result.error = "message has no payload";
    return result;
  }
  result.status = ParseStatus::good;
  return result;
}

const wire::Message* message_root(std::span<const std::uint8_t> verified_bytes) {
  return wire::GetMessage(verified_bytes.data() + kSizePrefixBytes);
}

void MessageParser::feed(std::span<const std::uint8_t> bytes) {
  if (!failed_.empty() || bytes.empty()) return;
  // Drop what earlier next() calls handed out; keep the unread tail at the front so every
  // message starts at an aligned address (FlatBuffers structs are read in place).
  if (read_ > 0) {
    const std::size_t rest = buffer_.size() - read_;
    if (rest > 0) std::memmove(buffer_.data(), buffer_.data() + read_, rest);
    buffer_.resize(rest);
    read_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

MessageParser::Next MessageParser::next() {
  Next out;
  if (!failed_.empty()) {
    out.status = ParseStatus::bad;
    out.error = failed_;
    return out;
  }
  if (read_ > 0 && read_ % 16 != 0) {
    // Realign the next message (rare: only when several messages arrive in one feed()).
    const std::size_t rest = buffer_.size() - read_;
    std::memmove(buffer_.data(), buffer_.data() + read_, rest);
    buffer_.resize(rest);
    read_ = 0;
  }
  const std::span<const std::uint8_t> pending(buffer_.data() + read_, buffer_.size() - read_);
  const VerifyResult verified = verify_message(pending, limits_);
  out.status = verified.status;
  if (verified.status == ParseStatus::bad) {
    failed_ = verified.error;
    out.error = verified.error;
    buffer_.clear();
    buffer_.shrink_to_fit();
    read_ = 0;
    return out;
  }
  if (verified.status == ParseStatus::need_more) {
    // Reserve for the body only now that its length passed the limit check.
    if (verified.message_bytes > 0 && buffer_.capacity() < read_ + verified.message_bytes) {
      buffer_.reserve(read_ + verified.message_bytes);
    }
    return out;
  }
  out.bytes = pending.first(verified.message_bytes);
  out.message = message_root(out.bytes);
  read_ += verified.message_bytes;
  return out;
}

}  // namespace fluidcast
