#pragma once
/// What a non-pressure force reads of one step's neighbourhoods: the fluid pairs in compressed
/// rows with V grad W_ij (V = m / rho0, the cubic spline), each particle's density relative to
/// rho0 and, with boundary particles, each fluid particle's boundary neighbours. A solver builds
/// it once per step (DfsphStep::update_neighbours); the forces only read it.

#include <cstddef>
#include <cstdint>

#include "sph/boundary_particles.hpp"
#include "sph/parallel_thresholds.hpp"

namespace fluidcast::sph::forces {

/// Non-owning; valid until the solver rebuilds its neighbour lists.
struct PairView {
  /// Fluid particles.
  std::size_t count = 0;
  /// Particle i's fluid neighbours are neighbour[offset[i]] .. neighbour[offset[i + 1] - 1]
  /// (itself excluded), with grad_x/y/z[p] = V grad_i W(x_i - x_j) for pair p.
  const std::uint32_t* offset = nullptr;
  const std::uint32_t* neighbour = nullptr;
  const float* grad_x = nullptr;
  const float* grad_y = nullptr;
  const float* grad_z = nullptr;
  /// rho_i / rho0 per fluid particle (fluid and boundary neighbours).
  const float* density = nullptr;
  /// Null without boundary particles; else particle i's boundary neighbours are
  /// wall_neighbour[wall_offset[i]] .. wall_neighbour[wall_offset[i + 1] - 1].
  const BoundaryParticles* boundary = nullptr;
  const std::uint32_t* wall_offset = nullptr;
  const std::uint32_t* wall_neighbour = nullptr;
};

/// Calls body(i) for every fluid particle of the view, on the OpenMP team above
/// kParallelNeighbourLoop particles (each call a gather for particle i alone).
template <class Body>
void for_each_particle(const PairView& pairs, Body&& body) {
  const auto n = static_cast<std::int64_t>(pairs.count);
#pragma omp parallel for schedule(static) if (n > kParallelNeighbourLoop)
  for (std::int64_t i = 0; i < n; ++i) body(static_cast<std::size_t>(i));
}

}  // namespace fluidcast::sph::forces
