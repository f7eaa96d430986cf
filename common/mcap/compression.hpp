#pragma once
/// Chunk compression (zstd, LZ4 frame format) and CRC-32, with decompression bounded by the
/// size the chunk declares, so a hostile chunk cannot make a reader allocate more.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fluidcast::mcap {

/// How chunk records are compressed in the file.
enum class Compression { none, lz4, zstd };

/// The chunk's `compression` string for `c`: "", "lz4" or "zstd".
[[nodiscard]] std::string_view compression_name(Compression c);
/// Parses a --compression flag value ("none", "lz4", "zstd"); false when unknown.
[[nodiscard]] bool parse_compression(std::string_view text, Compression& out);

/// CRC-32 (ISO-HDLC, the zlib/PNG one) of `bytes`, continuing from `crc` (0 to start).
[[nodiscard]] std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

/// Compresses chunk records; `level` is the codec's level (zstd 1..19, lz4 0..12).
[[nodiscard]] std::vector<std::uint8_t> compress(Compression c, std::span<const std::uint8_t> records,
                                                 int level);

/// Decompresses a chunk that declares `uncompressed_size` bytes into exactly that many bytes.
/// Throws McapError (message starts with what is wrong; the caller adds the offset) when the
/// codec is unknown, the data is corrupt, or it decompresses to more or fewer bytes.
[[nodiscard]] std::vector<std::uint8_t> decompress(std::string_view compression,
                                                   std::span<const std::uint8_t> compressed,
                                                   std::uint64_t uncompressed_size);

}  // namespace fluidcast::mcap
