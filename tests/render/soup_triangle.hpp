#pragma once
// A triangle of a TriangleSoupBuilder list as one value (positions and normals of its three
// corners), to compare, sort and look up triangles bit for bit in the surface tests.
#include <array>
#include <cstddef>
#include <vector>

#include "render/triangle_soup.hpp"

namespace fluidcast::surface {

using SoupTriangle = std::array<float, 18>;

// The triangle whose first corner is vertex t of `list`.
inline SoupTriangle soup_triangle_at(const std::vector<SoupVertex>& list, std::size_t t) {
  SoupTriangle out{};
  for (std::size_t v = 0; v < 3; ++v) {
    for (std::size_t c = 0; c < 3; ++c) {
      out[6 * v + c] = list[t + v].position[c];
      out[6 * v + 3 + c] = list[t + v].normal[c];
    }
  }
  return out;
}

}  // namespace fluidcast::surface
