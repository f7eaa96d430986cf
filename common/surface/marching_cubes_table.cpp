#include "surface/marching_cubes_table.hpp"

namespace fluidcast::surface {

std::array<std::int32_t, 256 * kTableRowLength> marching_cubes_table_texels() {
  std::array<std::int32_t, 256 * kTableRowLength> texels{};
  for (std::size_t c = 0; c < 256; ++c) {
    for (std::size_t i = 0; i < static_cast<std::size_t>(kTableRowLength); ++i) {
      texels[c * kTableRowLength + i] = kMarchingCubesTable.triangle_edges[c][i];
    }
  }
  return texels;
}

}  // namespace fluidcast::surface
