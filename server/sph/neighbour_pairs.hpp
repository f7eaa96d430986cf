#pragma once
/// One step's neighbourhoods as compressed rows, built once per step and read by the pressure
/// solve and the non-pressure forces alike: each fluid particle's fluid neighbours with
/// V grad W_ij (the cubic spline, V = m / rho0), its boundary neighbours with psi_b / m times
/// V grad W_ib and V W_ib, and per particle the sums a solver needs (relative density, gradient
/// sums, the wall lattice's share). Per-thread lists, then one copy into place: the rows come out
/// in particle order and every sum in a fixed neighbour order, so the result is bit-identical for
/// any thread count.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sph/boundary_particles.hpp"
#include "sph/forces/pair_view.hpp"
#include "sph/kernels.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/particle_set.hpp"

namespace fluidcast::sph {

/// The neighbour lists and their sums; the vectors are the solvers' to read between builds.
class NeighbourPairs {
 public:
  /// `volume` is V = m / rho0 of a fluid particle, `mass` m; `boundary` may be null (no wall
  /// pairs) and must outlive the lists.
  NeighbourPairs(float support_radius, float volume, float mass, const BoundaryParticles* boundary);

  /// Rebuilds everything at the current positions (`particles` sorted by cell in `grid`);
  /// `lattice_sums`: also the wall lattice's share and gradient per particle.
  void build(const ParticleSet& particles, const NeighbourGrid& grid, bool lattice_sums);
  /// What the forces read.
  [[nodiscard]] forces::PairView view() const;
  /// Bytes held.
  [[nodiscard]] std::size_t bytes() const;

  /// Fluid pairs: particle i's are offset[i] .. offset[i + 1] - 1, neighbour slot and V grad W_ij.
  std::vector<std::uint32_t> offset, neighbour;
  std::vector<float> grad_x, grad_y, grad_z;
  /// Per particle: rho / rho0 (fluid and boundary), its neighbour count (fluid and boundary),
  /// sum_j V grad W_ij + sum_b psi_b / m V grad W_ib, and sum_j |V grad W_ij|^2 (fluid only).
  std::vector<float> density;
  std::vector<std::uint32_t> neighbour_count;
  std::vector<float> grad_sum_x, grad_sum_y, grad_sum_z, grad_square_sum;
  /// Boundary pairs: particle i's are wall_offset[i] .. wall_offset[i + 1] - 1, the boundary
  /// particle, psi_b / m V grad W_ib and psi_b / m V W_ib.
  std::vector<std::uint32_t> wall_offset, wall_neighbour;
  std::vector<float> wall_grad_x, wall_grad_y, wall_grad_z, wall_w;
  /// With `lattice_sums`: the wall lattice's (sheets left out) share of each particle's density
  /// and its gradient sum; zero otherwise.
  std::vector<float> lattice_share, lattice_gx, lattice_gy, lattice_gz;
  /// psi_b / m per boundary particle: 1 on the wall lattice, Akinci's volume over the fluid's on sheets.
  std::vector<float> wall_scale;

 private:
  Kernels kernels_;
  float volume_;
  const BoundaryParticles* boundary_;
  /// Per-thread lists while building.
  struct ThreadLists {
    std::vector<std::uint32_t> neighbour;
    std::vector<float> gx, gy, gz;
    std::vector<std::uint32_t> wall;
    std::vector<float> wall_gx, wall_gy, wall_gz, wall_w;
    std::vector<float> r2, w, f;
    std::vector<std::uint32_t> candidate;
  };
  std::vector<ThreadLists> thread_lists_;
};

}  // namespace fluidcast::sph
