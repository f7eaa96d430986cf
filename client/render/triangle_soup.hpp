#pragma once
/// Marching cubes on the CPU into a triangle list for a non-indexed draw: the renderer's
/// marching-cubes stage where the "GPU" is the CPU (Mesa llvmpipe), so the same cores run compiled
/// C++ instead of a shader that recomputes every vertex.
///
/// The triangles are those of the geometry shader and of marching_cubes.comp, in the same order:
/// the active cells ascending, each cell's triangles in table order, with the same edge
/// interpolation and normals as extract_isosurface (the reference). What differs is the work.
/// The write sweeps the cells plane by plane, and each crossed lattice edge is looked at once, by
/// the cell that owns it (the cell whose corner 0 is the edge's lower end), into a per-thread
/// table of two planes of lattice points, so the whole pass stays in cache; each of the (about
/// six) triangle corners that use the edge then looks it up there, where the shaders compute it
/// for every corner. Without occlusion culling, which writes nearly every vertex several times,
/// the table gives a vertex computed whole once per edge. With it, which leaves most vertices out
/// (at 10k balls it keeps 70k triangles of 860k), the table gives the edge's t, and only the
/// corners of kept triangles get their position (a few operations from t) and their normal.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "surface/active_cells.hpp"
#include "surface/field_lattice.hpp"
#include "surface/marching_cubes.hpp"
#include "render/occlusion.hpp"

namespace fluidcast::surface {

/// One vertex of the list: position, then unit outward normal (24 bytes, tightly packed).
using SoupVertex = EdgeVertex;

/// Reusable workspace (its buffers keep their storage from frame to frame).
class TriangleSoupBuilder {
 public:
  /// Meshes `cells` (linear cell indices i + cx (j + cy k), ascending, each with a sign change at
  /// `iso_level`, as surface::active_cells gives them) and returns the number of vertices the
  /// list will hold: three per triangle. `cases`, when given, holds each cell's case (as
  /// ActiveCellFinder gives them), which spares reading the corners again. OpenMP over the cells.
  std::size_t prepare(const FieldLattice& lattice, float iso_level, std::span<const std::uint32_t> cells,
                      std::span<const std::uint8_t> cases = {});
  /// The same for the cells `finder` found in `lattice` at `iso_level`, taking its corner points,
  /// row and plane layout as they are (so nothing per cell is left to do here; the finder must
  /// stay unchanged until the last write).
  std::size_t prepare(const FieldLattice& lattice, float iso_level, const ActiveCellFinder& finder);

  /// Writes the list prepare() counted into `out` (room for that many vertices: a mapped GL
  /// buffer, say). OpenMP over the cells. The lattice and cells of prepare() must still be alive.
  /// Returns where the vertices lie: one range, the whole list, without `eye`. With `eye` (a
  /// perspective camera's position) only the triangles that face it are written, those that are
  /// counter-clockwise seen from it, as the rasteriser's back-face culling would keep, and near
  /// cells come first: cell planes in descending z when the eye is above the lattice's middle in
  /// z, and rows in descending y within a plane when it is above the middle in y, so that an early
  /// depth test rejects what lies behind before it is shaded (llvmpipe: 14 % less draw time at
  /// 10k balls). With `occlusion` too (begun for the same camera and this lattice), the cells and
  /// triangles it finds hidden are left out, and the order follows the eye more closely, as the
  /// culling keeps less when what lies in front comes first: cells along x near first too, and when
  /// the camera looks mostly along x or y, in four slabs across that axis, nearest first, each slab
  /// plane by plane (looking along x at 10k balls: 77k triangles kept against 120k in plane order).
  /// The planes are written in chunks, each packed from where the whole list would put it, so the
  /// result is one range per chunk (and slab) with triangles, in drawing order, with gaps between.
  struct Range {
    std::size_t first;  // vertex
    std::size_t count;  // vertices
  };
  const std::vector<Range>& write(SoupVertex* out, const float* eye = nullptr, OcclusionCuller* occlusion = nullptr);

  /// The vertices of the last prepare()'s list without repeats: one per crossed lattice edge.
  [[nodiscard]] std::size_t unique_vertices() {
    number_owned_edges();
    return unique_count_;
  }

 private:
  const FieldLattice* lattice_ = nullptr;
  std::span<const std::uint32_t> cells_;
  float iso_level_ = 0;
  // Per active cell, its case and its corner 0's lattice point; per row of points j + p[1] k (and
  // one more), its first active cell; per cell plane (and one more), its first vertex in the
  // list. Views of the finder's arrays, or of the own ones below.
  std::span<const std::uint8_t> cases_;
  std::span<const std::uint32_t> corner_points_;
  std::span<const std::uint32_t> row_begin_;
  std::vector<std::size_t> plane_vertex_;
  std::vector<std::uint8_t> own_cases_;
  std::vector<std::uint32_t> own_corner_points_;
  std::vector<std::uint32_t> own_row_begin_;
  // Per active cell, its first owned edge's number among all (the unique vertices' order), when
  // number_owned_edges() ran since the last prepare().
  std::vector<std::uint32_t> first_unique_;
  bool owned_edges_numbered_ = false;
  void number_owned_edges();
  // What both prepare()s begin with; false (and an empty list) when there is nothing to mesh.
  bool start_prepare(const FieldLattice& lattice, float iso_level, std::span<const std::uint32_t> cells);
  // Per thread, two planes of points: for each point's x, y and z edge (written for crossed edges
  // only), its t's bits or its unique vertex (see write()), for the planes z = k and z = k + 1 of
  // the cell plane being written.
  std::vector<std::vector<std::uint32_t>> plane_edges_;
  // Per unique vertex, computed whole when a write without occlusion culling needs them.
  std::vector<SoupVertex> unique_;
  bool vertices_complete_ = false;  // since the last prepare()
  void complete_vertices();
  std::vector<Range> ranges_;
  // write()'s stages (with the file's CellWriter and fill_plane_edges): the active cells of row j
  // of plane k, only those within [slab_lo, slab_hi) along x when slab_axis is 0; the ranges put
  // in drawing order (near slabs and chunks first) without the empty ones.
  [[nodiscard]] std::pair<std::size_t, std::size_t> row_cells(std::uint32_t j, std::size_t k, std::size_t slab_axis,
                                                              std::uint32_t slab_lo, std::uint32_t slab_hi) const;
  void order_ranges(bool down, std::size_t slabs);
  std::size_t plane_rows_ = 0;           // p[1]: rows of points per plane
  // Plane k's first active cell (k <= cz: the cells of planes k and after start there).
  [[nodiscard]] std::size_t plane_begin(std::size_t k) const { return row_begin_[k * plane_rows_]; }
  std::vector<std::size_t> chunk_end_;   // per chunk: where its last slab's triangles ended
  static constexpr std::size_t kSlabs = 4;
  std::size_t vertices_ = 0;
  std::size_t unique_count_ = 0;
};

}  // namespace fluidcast::surface
