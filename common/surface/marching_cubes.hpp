#pragma once
/// The CPU reference marching cubes (Lorensen & Cline 1987) over a FieldLattice, with the tables
/// of marching_cubes_table.hpp and the same edge interpolation as shaders/marching_cubes.geom:
/// the vertex on edge (a, b), a the lower corner, is p_a + t (p_b - p_a) with
/// t = (iso - f_a) / (f_b - f_a); its normal is the negated, normalised field gradient
/// (central differences at the lattice points, interpolated with the same t).

#include <array>
#include <cstdint>
#include <vector>

#include "surface/field_lattice.hpp"
#include "surface/triangle_mesh.hpp"

namespace fluidcast::surface {

/// Case index (bit c set when corner c >= iso) of the cell whose lowest corner is (i, j, k).
[[nodiscard]] int cell_case(const FieldLattice& lattice, int i, int j, int k, float iso_level);

/// Linear indices (i + cx (j + cy k), c = points - 1) of the cells with a sign change, ascending.
[[nodiscard]] std::vector<std::uint32_t> active_cells(const FieldLattice& lattice, float iso_level);

/// The surface vertex on the crossed lattice edge from point (i, j, k) along `axis` (0: x, 1: y,
/// 2: z), with the interpolation and normal above: extract_isosurface's, and the renderer's CPU
/// stage's (TriangleSoupBuilder) where an edge touches the lattice's faces.
struct EdgeVertex {
  std::array<float, 3> position;
  std::array<float, 3> normal;
};
[[nodiscard]] EdgeVertex edge_vertex(const FieldLattice& lattice, float iso_level, int i, int j, int k, int axis);

/// The iso-surface as a welded mesh (one vertex per crossed lattice edge) with gradient normals.
[[nodiscard]] TriangleMesh extract_isosurface(const FieldLattice& lattice, float iso_level);

}  // namespace fluidcast::surface
