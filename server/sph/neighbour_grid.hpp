#pragma once
/// Uniform-grid neighbour search with a counting sort by cell, after Green 2008 ("Particle
/// Simulation using CUDA") and Ihmsen et al. 2011 ("A parallel SPH implementation on multi-core
/// CPUs"): the cell size equals the support radius, so a particle's neighbours lie in its own and
/// the 26 adjacent cells. Cells are numbered row by row (x fastest), so the three cells of a row
/// are one contiguous range of the sorted particles: a query visits 9 ranges.

#include <cstdint>
#include <span>
#include <vector>

#include "protocol/messages.hpp"

namespace fluidcast::sph {

/// Sorts particles by grid cell and answers "which sorted particles may lie within one cell
/// size of this point". Positions outside the grid are clamped into its border cells, which
/// keeps the search exact for any position.
class NeighbourGrid {
 public:
  /// A grid over `bounds` (m) with cubic cells of `cell_size` (m, > 0).
  NeighbourGrid(const Box3f& bounds, float cell_size);

  /// Counting sort of the given positions by cell. Afterwards `order()[k]` is the input index
  /// of the particle that belongs in sorted slot k; the caller permutes its arrays accordingly
  /// and queries with the sorted positions.
  void build(std::span<const float> x, std::span<const float> y, std::span<const float> z);

  /// Sorted slot -> input index, from the last build.
  [[nodiscard]] std::span<const std::uint32_t> order() const { return order_; }

  /// Linear cell index of a point (clamped into the grid; NaN goes to cell 0).
  [[nodiscard]] std::uint32_t cell_of(float x, float y, float z) const {
    return (cell_coordinate(z, 2) * dims_[1] + cell_coordinate(y, 1)) * dims_[0] +
           cell_coordinate(x, 0);
  }

  /// Calls `visit(begin, end)` for each of the (up to) 9 contiguous ranges of sorted slots that
  /// hold the particles of the 27 cells around the point. Ranges come in a fixed order.
  template <class Visit>
  void for_each_candidate_range(float x, float y, float z, Visit&& visit) const {
    const std::uint32_t cx = cell_coordinate(x, 0);
    const std::uint32_t cy = cell_coordinate(y, 1);
    const std::uint32_t cz = cell_coordinate(z, 2);
    const std::uint32_t x0 = cx > 0 ? cx - 1 : 0;
    const std::uint32_t x1 = cx + 1 < dims_[0] ? cx + 1 : cx;
    const std::uint32_t y0 = cy > 0 ? cy - 1 : 0;
    const std::uint32_t y1 = cy + 1 < dims_[1] ? cy + 1 : cy;
    const std::uint32_t z0 = cz > 0 ? cz - 1 : 0;
    const std::uint32_t z1 = cz + 1 < dims_[2] ? cz + 1 : cz;
    for (std::uint32_t k = z0; k <= z1; ++k) {
      for (std::uint32_t j = y0; j <= y1; ++j) {
        const std::uint32_t row = (k * dims_[1] + j) * dims_[0];
        const std::uint32_t begin = cell_start_[row + x0];
        const std::uint32_t end = cell_start_[row + x1 + 1];
        if (begin != end) visit(begin, end);
      }
    }
  }

  /// The sorted slots j with |p - x_j|^2 < radius^2 (radius <= cell size), ascending; for tests
  /// and tools (the solver inlines the loop).
  void neighbours(std::span<const float> sorted_x, std::span<const float> sorted_y,
                  std::span<const float> sorted_z, float px, float py, float pz, float radius,
                  std::vector<std::uint32_t>& out) const;

  /// Cells per axis.
  [[nodiscard]] const std::uint32_t* dims() const { return dims_; }
  /// Total number of cells.
  [[nodiscard]] std::size_t cell_count() const { return cell_start_.size() - 1; }
  /// Bytes held per particle (cell index and order) and in total (cell table included).
  [[nodiscard]] std::size_t bytes() const;

 private:
  [[nodiscard]] std::uint32_t cell_coordinate(float p, int axis) const {
    const float f = (p - origin_[axis]) * inverse_cell_size_;
    // Written so that NaN lands in cell 0 and huge values in the last cell without UB.
    if (!(f >= 1.0f)) return 0;
    if (!(f < max_coordinate_[axis])) return dims_[axis] - 1;
    return static_cast<std::uint32_t>(f);
  }

  float origin_[3];
  float inverse_cell_size_;
  std::uint32_t dims_[3];
  float max_coordinate_[3];
  std::vector<std::uint32_t> cell_start_;  // ncells + 1 entries
  std::vector<std::uint32_t> cell_of_particle_;
  std::vector<std::uint32_t> order_;
};

}  // namespace fluidcast::sph
