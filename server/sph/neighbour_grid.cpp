#include "sph/neighbour_grid.hpp"

#include "sph/parallel_thresholds.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace fluidcast::sph {

NeighbourGrid::NeighbourGrid(const Box3f& bounds, float cell_size) {
  if (!(cell_size > 0.0f)) throw std::invalid_argument("NeighbourGrid: cell size must be > 0");
  inverse_cell_size_ = 1.0f / cell_size;
  const float lo[3] = {bounds.min.x, bounds.min.y, bounds.min.z};
  const float hi[3] = {bounds.max.x, bounds.max.y, bounds.max.z};
  double cells = 1;
  for (int a = 0; a < 3; ++a) {
    origin_[a] = lo[a];
    const double n = std::ceil(std::max(0.0f, hi[a] - lo[a]) / cell_size);
    dims_[a] = static_cast<std::uint32_t>(std::clamp(n, 1.0, 1.0e6));
    max_coordinate_[a] = static_cast<float>(dims_[a] - 1);
    cells *= dims_[a];
  }
  if (cells > 64.0 * 1024 * 1024)
    throw std::invalid_argument("NeighbourGrid: more than 2^26 cells; use a larger cell size");
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
}

void NeighbourGrid::build(std::span<const float> x, std::span<const float> y,
                          std::span<const float> z) {
  assert(x.size() == y.size() && x.size() == z.size());
  const std::size_t n = x.size();
  cell_of_particle_.resize(n);
  order_.resize(n);
  const auto count = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if(count > kParallelStreamingLoop)
  for (std::int64_t i = 0; i < count; ++i)
    cell_of_particle_[static_cast<std::size_t>(i)] =
        cell_of(x[static_cast<std::size_t>(i)], y[static_cast<std::size_t>(i)],
                z[static_cast<std::size_t>(i)]);

  // Counting sort (stable, so the order is deterministic): histogram, exclusive prefix sum, scatter.
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell_of_particle_[i] + 1];
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  // Scatter with a running cursor per cell; cell_start_ is restored by shifting afterwards.
  for (std::size_t i = 0; i < n; ++i) order_[cell_start_[cell_of_particle_[i]]++] = static_cast<std::uint32_t>(i);
  for (std::size_t c = cell_start_.size() - 1; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
}

void NeighbourGrid::neighbours(std::span<const float> sorted_x, std::span<const float> sorted_y,
                               std::span<const float> sorted_z, float px, float py, float pz,
                               float radius, std::vector<std::uint32_t>& out) const {
  out.clear();
  const float r2 = radius * radius;
  for_each_candidate_range(px, py, pz, [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t j = begin; j < end; ++j) {
      const float dx = px - sorted_x[j];
      const float dy = py - sorted_y[j];
      const float dz = pz - sorted_z[j];
      if (dx * dx + dy * dy + dz * dz < r2) out.push_back(j);
    }
  });
  std::sort(out.begin(), out.end());
}

std::size_t NeighbourGrid::bytes() const {
  return (cell_start_.capacity() + cell_of_particle_.capacity() + order_.capacity()) *
         sizeof(std::uint32_t);
}

}  // namespace fluidcast::sph
