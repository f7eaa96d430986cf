#pragma once
/// The active cells of a lattice (those with a sign change at the iso level) and their cases,
/// found 64 cells at a time: the renderer's per-frame cell pass.
///
/// surface::active_cells (the reference) reads a cell's eight corners one by one; at 128^3 that is
/// 17 M loads and a branch per cell, about 20 ms a frame on two cores. Here each row of points
/// becomes a word of inside bits (value >= iso) per 64 points first, and a row of cells is then a
/// few word operations: a cell is active where its eight corner bits are neither all set nor all
/// clear. Only the active cells (a quarter or less) are then visited one by one for their cases.
/// The result is the reference's list, in the same order, with the cases cell_case gives.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "surface/field_lattice.hpp"

namespace fluidcast::surface {

/// Reusable workspace (its buffers keep their storage from frame to frame).
class ActiveCellFinder {
 public:
  /// Finds the cells of `lattice` with a sign change at `iso_level`. OpenMP over the planes.
  void find(const FieldLattice& lattice, float iso_level);
  /// No cells (as for an empty lattice).
  void clear() {
    cells_.clear();
    cases_.clear();
    corner_points_.clear();
    row_first_.clear();
    plane_triangles_.clear();
  }

  /// Linear indices (i + cx (j + cy k), c = points - 1) of the active cells, ascending: the
  /// reference surface::active_cells's list.
  [[nodiscard]] std::span<const std::uint32_t> cells() const { return cells_; }
  /// Per active cell, its case (bit c set when corner c >= iso): cell_case's.
  [[nodiscard]] std::span<const std::uint8_t> cases() const { return cases_; }
  /// Triangles the marching-cubes table gives the active cells, all together.
  [[nodiscard]] std::size_t triangles() const { return plane_triangles_.empty() ? 0 : plane_triangles_.back(); }

  /// What a mesher would otherwise work out again from the list:
  /// per active cell, the lattice point of its corner 0 (i + p[0] (j + p[1] k));
  [[nodiscard]] std::span<const std::uint32_t> corner_points() const { return corner_points_; }
  /// per row of points j + p[1] k (p[1] p[2] of them, then one more), its first active cell, so
  /// that row r's cells are [row_first()[r], row_first()[r + 1]) (none on the rows j = p[1] - 1
  /// and k = p[2] - 1, where no cell has its corner 0);
  [[nodiscard]] std::span<const std::uint32_t> row_first() const { return row_first_; }
  /// per cell plane k (cz of them, then one more), the triangles of the cells before it.
  [[nodiscard]] std::span<const std::size_t> plane_triangles() const { return plane_triangles_; }

 private:
  std::vector<std::uint64_t> inside_;       // per row of points (j + p[1] k): its inside bits
  std::vector<std::size_t> plane_first_;    // per cell plane: its first active cell (cz + 1)
  std::vector<std::uint32_t> cells_;
  std::vector<std::uint8_t> cases_;
  std::vector<std::uint32_t> corner_points_;
  std::vector<std::uint32_t> row_first_;
  std::vector<std::size_t> plane_triangles_;
};

}  // namespace fluidcast::surface
