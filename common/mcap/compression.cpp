#include "mcap/compression.hpp"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <fmt/format.h>

#include <memory>

#include "mcap/mcap_error.hpp"

namespace fluidcast::mcap {

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::none: return "";
    case Compression::lz4: return "lz4";
    case Compression::zstd: return "zstd";
  }
  return "";
}

bool parse_compression(std::string_view text, Compression& out) {
  if (text == "none" || text.empty()) out = Compression::none;
  else if (text == "lz4") out = Compression::lz4;
  else if (text == "zstd") out = Compression::zstd;
  else return false;
  return true;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  return static_cast<std::uint32_t>(::crc32_z(crc, bytes.data(), bytes.size()));
}

std::vector<std::uint8_t> compress(Compression c, std::span<const std::uint8_t> records, int level) {
  std::vector<std::uint8_t> out;
  switch (c) {
    case Compression::none:
      out.assign(records.begin(), records.end());
      return out;
    case Compression::zstd: {
      out.resize(ZSTD_compressBound(records.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), records.data(), records.size(), level);
      if (ZSTD_isError(n) != 0u) throw McapError(fmt::format("zstd compression failed: {}", ZSTD_getErrorName(n)));
      out.resize(n);
      return out;
    }
    case Compression::lz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = records.size();
      prefs.compressionLevel = level;
      out.resize(LZ4F_compressFrameBound(records.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), records.data(), records.size(), &prefs);
      if (LZ4F_isError(n) != 0u) throw McapError(fmt::format("lz4 compression failed: {}", LZ4F_getErrorName(n)));
      out.resize(n);
      return out;
    }
  }
  return out;
}

namespace {

std::vector<std::uint8_t> decompress_lz4(std::span<const std::uint8_t> compressed, std::uint64_t size) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION)) != 0u) throw McapError("lz4: cannot create a decompression context");
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> dctx(raw, LZ4F_freeDecompressionContext);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(size));
  std::size_t in_pos = 0, out_pos = 0;
  std::size_t hint = 1;
  while (hint != 0) {
    std::size_t in_size = compressed.size() - in_pos;
    std::size_t out_size = out.size() - out_pos;
    if (in_size == 0) throw McapError("lz4 data ends before its frame is complete");
    std::uint8_t spare = 0;  // lets LZ4F report output beyond the declared size
    std::uint8_t* dst = out_size > 0 ? out.data() + out_pos : &spare;
    if (out_size == 0) out_size = 1;
    hint = LZ4F_decompress(dctx.get(), dst, &out_size, compressed.data() + in_pos, &in_size, nullptr);
    if (LZ4F_isError(hint) != 0u) throw McapError(fmt::format("lz4 data is corrupt: {}", LZ4F_getErrorName(hint)));
    if (dst == &spare && out_size > 0) throw McapError(fmt::format("lz4 data decompresses to more than the declared {} bytes", size));
    in_pos += in_size;
    out_pos += out_size;
    if (in_size == 0 && out_size == 0 && hint != 0) throw McapError("lz4 decompression makes no progress");
  }
  if (out_pos != out.size()) throw McapError(fmt::format("lz4 data decompresses to {} bytes, the chunk declares {}", out_pos, size));
  return out;
}

std::vector<std::uint8_t> decompress_zstd(std::span<const std::uint8_t> compressed, std::uint64_t size) {
  const unsigned long long content = ZSTD_getFrameContentSize(compressed.data(), compressed.size());
  if (content == ZSTD_CONTENTSIZE_ERROR) throw McapError("zstd data is not a zstd frame");
  if (content != ZSTD_CONTENTSIZE_UNKNOWN && content != size)
    throw McapError(fmt::format("zstd frame holds {} bytes, the chunk declares {}", content, size));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(size));
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), compressed.data(), compressed.size());
  if (ZSTD_isError(n) != 0u) throw McapError(fmt::format("zstd data is corrupt: {}", ZSTD_getErrorName(n)));
  if (n != out.size()) throw McapError(fmt::format("zstd data decompresses to {} bytes, the chunk declares {}", n, size));
  return out;
}

}  // namespace

std::vector<std::uint8_t> decompress(std::string_view compression, std::span<const std::uint8_t> compressed,
                                     std::uint64_t uncompressed_size) {
  if (compression.empty()) {
    if (compressed.size() != uncompressed_size)
      throw McapError(fmt::format("uncompressed chunk holds {} bytes but declares {}", compressed.size(), uncompressed_size));
    return {compressed.begin(), compressed.end()};
  }
  if (compression == "zstd") return decompress_zstd(compressed, uncompressed_size);
  if (compression == "lz4") return decompress_lz4(compressed, uncompressed_size);
  throw McapError(fmt::format("unsupported chunk compression '{}'", compression));
}

}  // namespace fluidcast::mcap
