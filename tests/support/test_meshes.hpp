#pragma once
/// Meshes with known area, volume and inside for the mesh and sampling tests.
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "mesh/triangle_mesh.hpp"

namespace fluidcast::testing {

/// A unit cube [0, 1]^3 as OBJ text: quads, `v/vt/vn` index forms and a negative index, as
/// exporters write them.
inline const char* cube_obj() {
  return "# cube\n"
         "o cube\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
         "vn 0 0 -1\n"
         "f 1/1/1 4/1/1 3/1/1 2/1/1\n"  // z = 0, facing -z
         "f 5//1 6//1 7//1 8//1\n"      // z = 1
         "f 1 2 6 5\n"                  // y = 0
         "f 4 8 7 3\n"                  // y = 1
         "f 1 5 8 4\n"                  // x = 0
         "f 2 3 7 -3\n";                // x = 1 (-3 is vertex 6)
}

/// An icosphere: the icosahedron's faces split `subdivisions` times, vertices pushed onto the
/// sphere (outward-facing, closed).
inline mesh::TriangleMesh icosphere(float radius, int subdivisions, Vec3f centre = {}) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> middle;
    const auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      if (const auto it = middle.find(key); it != middle.end()) return it->second;
      v.push_back({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2});
      return middle[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (const auto& tri : f) {
      const auto a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f.swap(next);
  }
  mesh::TriangleMesh m;
  for (const auto& p : v) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    m.vertices.push_back({centre.x + static_cast<float>(radius * p[0] / l), centre.y + static_cast<float>(radius * p[1] / l),
                          centre.z + static_cast<float>(radius * p[2] / l)});
  }
  m.triangles = f;
  return m;
}

}  // namespace fluidcast::testing
