#pragma once
/// Test support: damaging a recording the way a bad disk or a bad copy would.

#include <filesystem>
#include <fstream>

#include "mcap/mcap_reader.hpp"

namespace fluidcast::testing {

/// Flips one bit of the byte in the middle of `chunk` in the file at `path`.
inline void flip_byte_in(const std::filesystem::path& path, const mcap::ChunkIndex& chunk) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  const auto at = static_cast<std::streamoff>(chunk.chunk_start_offset + chunk.chunk_length / 2);
  char c = 0;
  f.seekg(at);
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x10);
  f.seekp(at);
  f.write(&c, 1);
}

}  // namespace fluidcast::testing
