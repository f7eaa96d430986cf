#include "surface/marching_cubes_table.hpp"

namespace fluidcast::surface {

std::array<std::uint32_t, 2 * 256> marching_cubes_table_texels() {
  std::array<std::uint32_t, 2 * 256> texels{};
  for (std::size_t c = 0; c < 256; ++c) {
    std::uint64_t packed = 0;
    const std::size_t edges = 3 * static_cast<std::size_t>(kMarchingCubesTable.triangle_count[c]);
    for (std::size_t k = 0; k < edges; ++k)
      packed |= static_cast<std::uint64_t>(kMarchingCubesTable.triangle_edges[c][k] & 15) << (4 * k);
    texels[2 * c] = static_cast<std::uint32_t>(packed);
    texels[2 * c + 1] = static_cast<std::uint32_t>(packed >> 32) |
                        static_cast<std::uint32_t>(kMarchingCubesTable.triangle_count[c]) << 28;
  }
  return texels;
}

}  // namespace fluidcast::surface
