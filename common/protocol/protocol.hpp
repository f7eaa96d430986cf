#pragma once
/// fluidcast wire protocol constants shared by server, client and recordings.
/// The byte layout is documented in docs/protocol.md.

#include <cstddef>
#include <cstdint>

namespace fluidcast {

/// Bumped only when a change cannot be ignored safely by older peers (docs/protocol.md).
inline constexpr std::uint32_t kProtocolVersion = 1;

/// FlatBuffers file identifier of every fluidcast message.
inline constexpr char kFileIdentifier[] = "FLC1";

/// Length of the little-endian uint32 size prefix before each FlatBuffer.
inline constexpr std::size_t kSizePrefixBytes = 4;

/// Default TCP port of fluidcast-server.
inline constexpr std::uint16_t kDefaultPort = 7878;

/// Largest message a server accepts from a client (Hello, Control, Bye are a few hundred bytes).
inline constexpr std::size_t kMaxClientMessageBytes = 4 * 1024;

/// Largest message a client accepts from a server by default: 16 bytes per particle plus extras
/// for up to ~8M particles.
inline constexpr std::size_t kMaxServerMessageBytes = 256 * 1024 * 1024;

}  // namespace fluidcast
