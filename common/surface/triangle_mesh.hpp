#pragma once
/// An indexed triangle mesh with the measures the accuracy tests and the report need.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace fluidcast::surface {

/// Topological facts about a mesh (after welding).
struct MeshTopology {
  /// Every undirected edge is used by exactly two triangles.
  bool watertight = false;
  /// Every directed edge appears at most once (neighbours traverse a shared edge oppositely).
  bool consistently_oriented = false;
  /// V - E + F.
  long euler_characteristic = 0;
  /// Connected components (through shared vertices).
  int components = 0;
};

/// Triangles over shared vertices, wound counter-clockwise seen from outside.
struct TriangleMesh {
  std::vector<std::array<float, 3>> vertices;
  /// Unit normals per vertex (may be empty).
  std::vector<std::array<float, 3>> normals;
  /// Three vertex indices per triangle.
  std::vector<std::uint32_t> indices;

  [[nodiscard]] std::size_t triangle_count() const { return indices.size() / 3; }
  /// Sum of triangle areas.
  [[nodiscard]] double area() const;
  /// Signed enclosed volume (divergence theorem); positive for outward winding.
  [[nodiscard]] double enclosed_volume() const;
  /// Watertightness, orientation, Euler characteristic and components.
  [[nodiscard]] MeshTopology topology() const;

  /// Merges vertices of a triangle soup (three per triangle) closer than `tolerance`.
  [[nodiscard]] static TriangleMesh weld(std::span<const std::array<float, 3>> soup, float tolerance);
};

}  // namespace fluidcast::surface
