#include "surface/triangle_mesh.hpp"

#include <cmath>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

namespace fluidcast::surface {

namespace {

std::array<double, 3> sub(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return {static_cast<double>(a[0]) - b[0], static_cast<double>(a[1]) - b[1], static_cast<double>(a[2]) - b[2]};
}
std::array<double, 3> cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

struct DisjointSets {
  std::vector<std::uint32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

}  // namespace

double TriangleMesh::area() const {
  double total = 0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const auto c = cross(sub(vertices[indices[t + 1]], vertices[indices[t]]),
                         sub(vertices[indices[t + 2]], vertices[indices[t]]));
    total += 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  }
  return total;
}

double TriangleMesh::enclosed_volume() const {
  double total = 0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const auto& a = vertices[indices[t]];
    const auto& b = vertices[indices[t + 1]];
    const auto& c = vertices[indices[t + 2]];
    const std::array<double, 3> ad{a[0], a[1], a[2]};
    const auto bc = cross({static_cast<double>(b[0]), static_cast<double>(b[1]), static_cast<double>(b[2])},
                          {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])});
    total += (ad[0] * bc[0] + ad[1] * bc[1] + ad[2] * bc[2]) / 6.0;
  }
  return total;
}

MeshTopology TriangleMesh::topology() const {
  MeshTopology result;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    for (int e = 0; e < 3; ++e) {
      ++directed[{indices[t + static_cast<std::size_t>(e)], indices[t + static_cast<std::size_t>((e + 1) % 3)]}];
    }
  }
  result.watertight = true;
  result.consistently_oriented = true;
  long undirected = 0;
  for (const auto& [edge, count] : directed) {
    if (count != 1) result.consistently_oriented = false;
    const auto reverse = directed.find({edge.second, edge.first});
    const int reverse_count = reverse == directed.end() ? 0 : reverse->second;
    if (count + reverse_count != 2) result.watertight = false;
    if (edge.first < edge.second || reverse_count == 0) ++undirected;
  }
  // Vertices that some triangle uses.
  std::vector<bool> used(vertices.size(), false);
  for (std::uint32_t i : indices) used[i] = true;
  long vertex_count = 0;
  for (bool u : used) vertex_count += u ? 1 : 0;
  result.euler_characteristic = vertex_count - undirected + static_cast<long>(triangle_count());
  DisjointSets sets(vertices.size());
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    sets.join(indices[t], indices[t + 1]);
    sets.join(indices[t], indices[t + 2]);
  }
  for (std::uint32_t v = 0; v < vertices.size(); ++v) {
    if (used[v] && sets.find(v) == v) ++result.components;
  }
  return result;
}

TriangleMesh TriangleMesh::weld(std::span<const std::array<float, 3>> soup, float tolerance) {
  TriangleMesh mesh;
  // Snap to cells of size `tolerance`; look in the 27 neighbouring cells for a match.
  using Key = std::tuple<long, long, long>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>(std::get<0>(k) * 73856093L ^ std::get<1>(k) * 19349663L ^ std::get<2>(k) * 83492791L);
    }
  };
  std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> cells;
  const float t2 = tolerance * tolerance;
  for (const auto& p : soup) {
    const Key key{std::lround(std::floor(p[0] / tolerance)), std::lround(std::floor(p[1] / tolerance)),
                  std::lround(std::floor(p[2] / tolerance))};
    std::int64_t found = -1;
    for (long dx = -1; dx <= 1 && found < 0; ++dx) {
      for (long dy = -1; dy <= 1 && found < 0; ++dy) {
        for (long dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = cells.find({std::get<0>(key) + dx, std::get<1>(key) + dy, std::get<2>(key) + dz});
          if (it == cells.end()) continue;
          for (std::uint32_t v : it->second) {
            const auto& q = mesh.vertices[v];
            const float d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
            if (d2 <= t2) {
              found = v;
              break;
            }
          }
        }
      }
    }
    if (found < 0) {
      found = static_cast<std::int64_t>(mesh.vertices.size());
      mesh.vertices.push_back(p);
      cells[key].push_back(static_cast<std::uint32_t>(found));
    }
    mesh.indices.push_back(static_cast<std::uint32_t>(found));
  }
  return mesh;
}

}  // namespace fluidcast::surface
