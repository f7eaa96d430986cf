#include "surface/marching_cubes.hpp"

#include <cmath>
#include <unordered_map>

#include "surface/marching_cubes_table.hpp"

namespace fluidcast::surface {

int cell_case(const FieldLattice& lattice, int i, int j, int k, float iso_level) {
  int c = 0;
  for (int corner = 0; corner < 8; ++corner) {
    if (lattice.at(i + (corner & 1), j + ((corner >> 1) & 1), k + ((corner >> 2) & 1)) >= iso_level) {
      c |= 1 << corner;
    }
  }
  return c;
}

std::vector<std::uint32_t> active_cells(const FieldLattice& lattice, float iso_level) {
  std::vector<std::uint32_t> cells;
  const auto p = lattice.points();
  if (p[0] < 2 || p[1] < 2 || p[2] < 2) return cells;
  for (int k = 0; k + 1 < p[2]; ++k) {
    for (int j = 0; j + 1 < p[1]; ++j) {
      for (int i = 0; i + 1 < p[0]; ++i) {
        const int c = cell_case(lattice, i, j, k, iso_level);
        if (c != 0 && c != 255) {
          cells.push_back(static_cast<std::uint32_t>(i + (p[0] - 1) * (j + (p[1] - 1) * k)));
        }
      }
    }
  }
  return cells;
}

EdgeVertex edge_vertex(const FieldLattice& lattice, float iso_level, int i, int j, int k, int axis) {
  const int bi = i + (axis == 0 ? 1 : 0), bj = j + (axis == 1 ? 1 : 0), bk = k + (axis == 2 ? 1 : 0);
  const float fa = lattice.at(i, j, k);
  const float fb = lattice.at(bi, bj, bk);
  const float t = (iso_level - fa) / (fb - fa);
  const auto pa = lattice.position(i, j, k);
  const auto pb = lattice.position(bi, bj, bk);
  const auto ga = lattice.gradient(i, j, k);
  const auto gb = lattice.gradient(bi, bj, bk);
  EdgeVertex out{};
  for (std::size_t d = 0; d < 3; ++d) {
    out.position[d] = pa[d] + t * (pb[d] - pa[d]);
    out.normal[d] = -(ga[d] + t * (gb[d] - ga[d]));
  }
  const float len = std::sqrt(out.normal[0] * out.normal[0] + out.normal[1] * out.normal[1] + out.normal[2] * out.normal[2]);
  if (len > 0) {
    for (float& v : out.normal) v /= len;
  }
  return out;
}

TriangleMesh extract_isosurface(const FieldLattice& lattice, float iso_level) {
  TriangleMesh mesh;
  const auto p = lattice.points();
  if (p[0] < 2 || p[1] < 2 || p[2] < 2) return mesh;
  // One vertex per crossed lattice edge: key = lower point index * 3 + axis.
  std::unordered_map<std::uint64_t, std::uint32_t> edge_vertices;
  const auto vertex_on = [&](int i, int j, int k, int edge) -> std::uint32_t {
    const auto& ec = kEdgeCorners[static_cast<std::size_t>(edge)];
    const int a = ec[0], b = ec[1];
    const int ai = i + (a & 1), aj = j + ((a >> 1) & 1), ak = k + ((a >> 2) & 1);
    const int axis = (b ^ a) == 1 ? 0 : ((b ^ a) == 2 ? 1 : 2);
    const std::uint64_t key = static_cast<std::uint64_t>(lattice.index(ai, aj, ak)) * 3u + static_cast<std::uint64_t>(axis);
    const auto it = edge_vertices.find(key);
    if (it != edge_vertices.end()) return it->second;
    const EdgeVertex v = edge_vertex(lattice, iso_level, ai, aj, ak, axis);
    const auto id = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(v.position);
    mesh.normals.push_back(v.normal);
    edge_vertices.emplace(key, id);
    return id;
  };
  for (std::uint32_t cell : active_cells(lattice, iso_level)) {
    const int cx = p[0] - 1, cy = p[1] - 1;
    const int i = static_cast<int>(cell % static_cast<std::uint32_t>(cx));
    const int j = static_cast<int>((cell / static_cast<std::uint32_t>(cx)) % static_cast<std::uint32_t>(cy));
    const int k = static_cast<int>(cell / static_cast<std::uint32_t>(cx * cy));
    const auto& row = kMarchingCubesTable.triangle_edges[static_cast<std::size_t>(cell_case(lattice, i, j, k, iso_level))];
    for (std::size_t e = 0; row[e] >= 0; ++e) mesh.indices.push_back(vertex_on(i, j, k, row[e]));
  }
  return mesh;
}

}  // namespace fluidcast::surface
