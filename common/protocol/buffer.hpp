#pragma once
/// An immutable encoded message (size prefix + FlatBuffer), built once and shared by every
/// session, the recorder and the tests without copies.

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <flatbuffers/detached_buffer.h>

namespace fluidcast {

/// Owns the bytes of one size-prefixed message; never changes after construction.
class Buffer {
 public:
  /// Takes the builder's finished bytes without copying them.
  explicit Buffer(flatbuffers::DetachedBuffer detached) : detached_(std::move(detached)) {}
  /// Takes bytes read from a socket or a file.
  explicit Buffer(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) {}

  /// The whole message, size prefix included.
  [[nodiscard]] std::span<const std::uint8_t> bytes() const {
    if (detached_.data() != nullptr) return {detached_.data(), detached_.size()};
    return {bytes_.data(), bytes_.size()};
  }
  [[nodiscard]] std::size_t size() const { return bytes().size(); }

 private:
  flatbuffers::DetachedBuffer detached_;
  std::vector<std::uint8_t> bytes_;
};

/// How encoded messages travel between threads: shared, immutable.
using SharedBuffer = std::shared_ptr<const Buffer>;

}  // namespace fluidcast
